//! `frame-audit perturb`: how much each edge on a path, its uncertainty and a latency move
//! one point (`frame_audit::perturb`): the closed-form sensitivities ranked, a seeded Monte
//! Carlo run, and the latency's move, per edge and all together.

use std::path::Path;

use anyhow::Context as _;
use frame_audit::FrameId;
use frame_audit::bag::TreeAtOptions;
use frame_audit::evidence::EvidenceRecord;
use frame_audit::perturb::{
    Draws, EdgeSigma, NoiseModel, PerturbError, PerturbRequest, Perturbation,
};
use frame_audit::tree::{EdgeSample, EdgeSpec, FrameTree, LookupTime, TreeConfig};
use serde_json::{Value, json};

use super::{parse_point, parse_time};
use crate::answer;
use crate::input::{InputArgs, Loaded};
use crate::output::{Outcome, Output, Status};
use crate::recording;

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Input: a tree file (.yaml, .yml, .json), a URDF, a ROS 2 bag (.mcap, .db3 or a rosbag2 \
directory: its tree at --at, as `diagnose` reads it), or a recording (.rrd) or evidence \
record (.json with a schema_version) whose recorded lookups' edges make the tree.

Noise: every edge gets --sigma-mm and --sigma-deg (per axis of its translation and of its \
rotation vector) unless the tree file gives the edge its own `uncertainty: \
{translation_mm, rotation_deg}`. The perturbation of an edge parent_from_child = (R, t) is \
(R Exp(dtheta), t + dt), dt in the parent's coordinates, dtheta in the child's.

Exit status: 0 when the perturbation was computed, 1 when the tree cannot answer the \
lookup (no path, extrapolation, at --at or at --at minus the latency), 2 on bad input.")]
pub struct Args {
    #[command(flatten)]
    input: InputArgs,
    /// The frame the point lands in.
    #[arg(long)]
    target: String,
    /// The frame the point is given in.
    #[arg(long)]
    source: String,
    /// The point in the source frame, metres: `X,Y,Z`.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    point: [f64; 3],
    /// When: `latest` (tf2's latest common time), seconds (`1.5`) or nanoseconds
    /// (`1500000000ns`).
    #[arg(long, value_name = "T", default_value = "latest", value_parser = parse_time)]
    at: LookupTime,
    /// Every edge's translation noise, mm (standard deviation per axis).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    sigma_mm: f64,
    /// Every edge's rotation noise, degrees (standard deviation per axis of the rotation
    /// vector).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.1,
        allow_hyphen_values = true
    )]
    sigma_deg: f64,
    /// Monte Carlo samples.
    #[arg(long, value_name = "N", default_value_t = 10_000)]
    samples: usize,
    /// The Monte Carlo seed: the same seed gives the same draws.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// How far the point moves when each dynamic edge is read this many ms earlier.
    #[arg(long, value_name = "MS", allow_hyphen_values = true)]
    latency_ms: Option<f64>,
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        let (loaded, at) = self.load()?;
        let noise = noise_model(&self, &loaded)?;
        let request = PerturbRequest {
            target: FrameId::new(&self.target)?,
            source: FrameId::new(&self.source)?,
            point_m: self.point,
            at_ns: match at {
                LookupTime::At(stamp) => Some(stamp.nanos()),
                LookupTime::Latest => None,
            },
            noise,
            draws: Draws {
                samples: self.samples,
                seed: self.seed,
            },
            latency_ms: self.latency_ms,
        };
        let recorder = open_recorder(out, &loaded)?;
        // The perturbed lookup itself, drawn hop by hop in the recording's usual layout.
        recording::lookup(&recorder, &loaded.tree, &self.target, &self.source, at);
        let result = match Perturbation::run(&loaded.tree, &request) {
            Ok(result) => result,
            Err(PerturbError::Tree(e)) => {
                answer::print_tree_error(out, "perturb: lookup failed", &e);
                recording::finish(&recorder, out)?;
                return Ok(Status::Findings);
            }
            Err(e @ PerturbError::LatencyExtrapolation { .. }) => {
                if out.json {
                    println!(
                        "{}",
                        answer::error_json("extrapolation_past", &e.to_string())
                    );
                } else {
                    eprintln!(
                        "{}: {e}",
                        out.severity(frame_audit::check::Severity::Error, "perturb")
                    );
                }
                recording::finish(&recorder, out)?;
                return Ok(Status::Findings);
            }
            Err(e) => return Err(anyhow::Error::new(e).context(loaded.name.clone()).into()),
        };
        if out.json {
            println!("{}", json_of(&result));
        } else {
            print!("{}", text_of(&result, out));
        }
        record(&recorder, &result);
        recording::finish(&recorder, out)?;
        Ok(Status::Clean)
    }

    /// The robot and the time to ask at (a bag's --at read as `diagnose` reads it).
    fn load(&self) -> anyhow::Result<(Loaded, LookupTime)> {
        let path = &self.input.file;
        let format = self.input.format.as_deref();
        if format.is_none() && is_bag(path) {
            let bag = frame_audit::bag::tree_at(path, self.at, &TreeAtOptions::default())
                .with_context(|| format!("{}: cannot read the bag's tree", path.display()))?;
            let at = bag.time.lookup_time();
            return Ok((loaded_from_tree(path, bag.tree), at));
        }
        if format.is_none() && is_evidence(path) {
            let file = super::evidence_file::read(path)?;
            let tree = tree_of_record(&file.record)
                .with_context(|| format!("{}: the recorded edges make no tree", path.display()))?;
            return Ok((loaded_from_tree(path, tree), self.at));
        }
        Ok((self.input.load()?, self.at))
    }
}

/// Whether `path` is a ROS 2 bag: a directory, or an `.mcap` or `.db3` file.
fn is_bag(path: &Path) -> bool {
    path.is_dir()
        || path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("mcap") || e.eq_ignore_ascii_case("db3"))
}

/// A recording, or a JSON file holding an evidence record (not a tree file).
fn is_evidence(path: &Path) -> bool {
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if extension.eq_ignore_ascii_case("rrd") {
        return true;
    }
    extension.eq_ignore_ascii_case("json")
        && std::fs::read_to_string(path).is_ok_and(|text| text.contains("\"frame_audit_version\""))
}

fn loaded_from_tree(path: &Path, tree: FrameTree) -> Loaded {
    Loaded {
        name: path.display().to_string(),
        file: frame_audit::spec::from_tree(&tree),
        findings: Vec::new(),
        tree,
        refused: Vec::new(),
    }
}

/// One recorded sample of an edge.
struct Recorded<'a> {
    parent: &'a str,
    child: &'a str,
    is_static: bool,
    sample: frame_audit::evidence::SampleEvidence,
}

/// A tree holding every sample the record's lookups used (each once), in metres.
fn tree_of_record(record: &EvidenceRecord) -> anyhow::Result<FrameTree> {
    use frame_audit::evidence::HopSource;
    let mut samples: Vec<Recorded<'_>> = Vec::new();
    for edge in record.lookups.iter().flat_map(|l| &l.edges) {
        let used = match &edge.source {
            HopSource::Static(s) | HopSource::Exact(s) => vec![*s],
            HopSource::Between { earlier, later, .. } => vec![*earlier, *later],
        };
        for sample in used {
            let seen = samples.iter().any(|k| {
                k.parent == edge.parent
                    && k.child == edge.child
                    && k.sample.stamp_ns == sample.stamp_ns
            });
            if !seen {
                samples.push(Recorded {
                    parent: &edge.parent,
                    child: &edge.child,
                    is_static: edge.is_static,
                    sample,
                });
            }
        }
    }
    samples.sort_by_key(|s| s.sample.stamp_ns);
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        anyhow::bail!("the record holds no lookup with edges");
    };
    let span_ns = last.sample.stamp_ns.saturating_sub(first.sample.stamp_ns);
    let tree = FrameTree::try_with_config(TreeConfig {
        cache_window_ns: span_ns.saturating_add(1),
        ..TreeConfig::default()
    })?;
    for s in samples {
        let handle = tree.edge_handle(
            s.parent,
            s.child,
            EdgeSpec {
                unit: frame_audit::LengthUnit::Meter,
                authority: None,
                is_static: s.is_static,
            },
        )?;
        tree.insert(
            &handle,
            &EdgeSample {
                stamp: frame_audit::Stamp::from_nanos(s.sample.stamp_ns),
                rotation_xyzw: s.sample.pose.quat_xyzw,
                translation: s.sample.pose.translation_m,
            },
        )?;
    }
    Ok(tree)
}

/// --sigma-mm and --sigma-deg for every edge; a tree file's `uncertainty` for its edge.
fn noise_model(args: &Args, loaded: &Loaded) -> anyhow::Result<NoiseModel> {
    for (flag, value, unit) in [
        ("--sigma-mm", args.sigma_mm, "millimetres"),
        ("--sigma-deg", args.sigma_deg, "degrees"),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            anyhow::bail!("{flag} {value}: expected a finite number of {unit} >= 0");
        }
    }
    let mut noise = NoiseModel::new(EdgeSigma::from_mm_deg(args.sigma_mm, args.sigma_deg))
        .context("--sigma-mm/--sigma-deg")?;
    for edge in &loaded.file.edges {
        if let Some(u) = edge.uncertainty {
            noise = noise
                .with_edge(
                    FrameId::new(&edge.parent)?,
                    FrameId::new(&edge.child)?,
                    EdgeSigma::from_mm_deg(u.translation_mm, u.rotation_deg),
                )
                .with_context(|| format!("{}: uncertainty", loaded.name))?;
        }
    }
    Ok(noise)
}

/// `--json`: exactly issue 19's fields.
pub fn json_of(p: &Perturbation) -> Value {
    let s = &p.sensitivity;
    let m = &p.monte_carlo;
    let dominant = s
        .dominant()
        .map(|d| json!({"parent": d.parent.as_str(), "child": d.child.as_str()}));
    json!({
        "target": s.target.as_str(),
        "source": s.source.as_str(),
        "at_ns": s.at_ns,
        "point_m": s.point_m,
        "landed_m": s.landed_m,
        "edges": s.edges.iter().map(|e| json!({
            "parent": e.parent.as_str(),
            "child": e.child.as_str(),
            "d_point_d_translation": e.d_point_d_translation,
            "d_point_d_rotation": e.d_point_d_rotation,
            "translation_gain": e.translation_gain,
            "rotation_gain_m_per_rad": e.rotation_gain_m_per_rad,
        })).collect::<Vec<_>>(),
        "dominant": dominant,
        "linearized": {"covariance_m2": p.linearized.covariance_m2},
        "monte_carlo": {
            "samples": m.samples,
            "seed": m.seed,
            "mean_m": m.mean_m,
            "covariance_m2": m.covariance_m2,
            "ellipsoid_95_half_axes_m": m.ellipsoid_95_half_axes_m,
            "variance_share": m.variance_share.iter().map(|v| json!({
                "parent": v.parent.as_str(),
                "child": v.child.as_str(),
                "share": v.share,
            })).collect::<Vec<_>>(),
        },
        "latency": p.latency.as_ref().map(|l| json!({
            "latency_ms": l.latency_ms,
            "moved_m": l.moved_m,
            "per_edge": l.per_edge.iter().map(|e| json!({
                "parent": e.parent.as_str(),
                "child": e.child.as_str(),
                "moved_m": e.moved_m,
            })).collect::<Vec<_>>(),
        })),
    })
}

/// A length in the unit a person reads it in.
pub fn length(m: f64) -> String {
    let a = m.abs();
    if a >= 1.0 {
        format!("{m:.3} m")
    } else if a >= 0.01 {
        format!("{:.1} cm", m * 100.0)
    } else if a >= 1e-4 {
        format!("{:.2} mm", m * 1000.0)
    } else {
        format!("{:.1} um", m * 1e6)
    }
}

fn point(p: [f64; 3]) -> String {
    format!("[{:.4}, {:.4}, {:.4}]", p[0], p[1], p[2])
}

fn trace(c: &[[f64; 3]; 3]) -> f64 {
    c[0][0] + c[1][1] + c[2][2]
}

fn sigma_text(sigma: EdgeSigma) -> String {
    format!(
        "{} mm, {} deg",
        sigma.translation_m * 1000.0,
        sigma.rotation_rad.to_degrees()
    )
}

/// The human report.
pub fn text_of(p: &Perturbation, out: &Output) -> String {
    use std::fmt::Write as _;
    let s = &p.sensitivity;
    let m = &p.monte_carlo;
    let mut text = String::new();
    let when = match p.request.at_ns {
        Some(_) => format!("time {}", frame_audit::Stamp::from_nanos(s.at_ns)),
        None => format!(
            "latest common time {}",
            frame_audit::Stamp::from_nanos(s.at_ns)
        ),
    };
    let name = format!("{}_from_{}", s.target, s.source);
    let _ = writeln!(
        text,
        "{} at {when}: the point {} m lands at {} m",
        out.bold(&name),
        point(s.point_m),
        point(s.landed_m)
    );
    let _ = writeln!(
        text,
        "Sensitivity per edge (m per m of its translation, m per rad of its rotation), largest first:"
    );
    for (rank, &i) in s.ranked.iter().enumerate() {
        let e = &s.edges[i];
        let _ = writeln!(
            text,
            "  {}. {} -> {} ({}, walked {}): {:.3} m/m, {:.4} m/rad",
            rank + 1,
            e.parent,
            e.child,
            if e.is_static { "static" } else { "dynamic" },
            match e.direction {
                frame_audit::tree::HopDirection::Up => "up",
                frame_audit::tree::HopDirection::Down => "down",
            },
            e.translation_gain,
            e.rotation_gain_m_per_rad
        );
    }
    if let Some(d) = s.dominant() {
        let _ = writeln!(
            text,
            "Dominant edge: {}: 1 mrad of its rotation moves the point {}",
            out.bold(&format!("{} -> {}", d.parent, d.child)),
            length(d.rotation_gain_m_per_rad * 1e-3)
        );
    }
    let own = m.noise.per_edge.len();
    let _ = writeln!(
        text,
        "Monte Carlo: {} samples, seed {}, every edge {}{}:",
        m.samples,
        m.seed,
        sigma_text(m.noise.default),
        if own == 0 {
            String::new()
        } else {
            format!(" ({own} with the tree file's own uncertainty)")
        }
    );
    let shift = ((0..3)
        .map(|i| (m.mean_m[i] - s.landed_m[i]).powi(2))
        .sum::<f64>())
    .sqrt();
    let _ = writeln!(
        text,
        "  mean {} m, {} from where the point lands",
        point(m.mean_m),
        length(shift)
    );
    let [a, b, c] = m.ellipsoid_95_half_axes_m;
    let _ = writeln!(
        text,
        "  95 % ellipsoid half-axes: {}, {}, {}",
        length(a),
        length(b),
        length(c)
    );
    let _ = writeln!(
        text,
        "  spread (RMS distance): Monte Carlo {}, closed form (linearised) {}",
        length(trace(&m.covariance_m2).max(0.0).sqrt()),
        length(trace(&p.linearized.covariance_m2).max(0.0).sqrt())
    );
    let mut shares: Vec<_> = m.variance_share.iter().collect();
    shares.sort_by(|x, y| y.share.total_cmp(&x.share));
    let listed: Vec<String> = shares
        .iter()
        .map(|v| format!("{} -> {} {:.1} %", v.parent, v.child, v.share * 100.0))
        .collect();
    let _ = writeln!(text, "  share of the variance: {}", listed.join(", "));
    if let Some(l) = &p.latency {
        if l.per_edge.is_empty() {
            let _ = writeln!(
                text,
                "Latency {} ms: no dynamic edge on the path; the point does not move",
                l.latency_ms
            );
        }
        for e in &l.per_edge {
            let _ = writeln!(
                text,
                "A {} ms lag on {} -> {} moves the point {} at this time",
                l.latency_ms,
                e.parent,
                e.child,
                length(e.moved_m)
            );
        }
        if l.per_edge.len() > 1 {
            let _ = writeln!(
                text,
                "All {} dynamic edges {} ms late move it {}",
                l.per_edge.len(),
                l.latency_ms,
                length(l.moved_m)
            );
        }
    }
    text
}

#[cfg(feature = "rerun")]
fn open_recorder(out: &Output, loaded: &Loaded) -> anyhow::Result<recording::Recorder> {
    recording::open_perturbation(out, loaded)
}

#[cfg(not(feature = "rerun"))]
fn open_recorder(out: &Output, loaded: &Loaded) -> anyhow::Result<recording::Recorder> {
    recording::open(out, loaded)
}

#[cfg(feature = "rerun")]
fn record(recorder: &recording::Recorder, result: &Perturbation) {
    recorder.perturbation(result);
}

#[cfg(not(feature = "rerun"))]
fn record(_recorder: &recording::Recorder, _result: &Perturbation) {}
