//! `frame-audit diagnose`: from known points that land in the wrong place to the edge and
//! the mistake that explain it (`frame_audit::diagnose`), with the tree file's provenance
//! (the rotation form each edge was written in, the product it was composed from).

use std::path::Path;

use anyhow::Context as _;
use frame_audit::bag::{BagClock, BagTime, BagTree, RefusedSample, TreeAtOptions};
use frame_audit::check::Severity;
use frame_audit::diagnose::{
    self, AngleUnit, Composition, EdgeProvenance, KnownPoint, Options, Provenance, QuaternionOrder,
    Query, RotationForm,
};
use frame_audit::spec::{EdgeEntry, FileFinding, PoseEntry, Rotation, TreeFile};
use frame_audit::spec::{SampleEntry, StampForm};
use frame_audit::tree::{LookupTime, Pose};
use frame_audit::{LengthUnit, Stamp};

use super::{parse_point, parse_time};
use crate::input::{InputArgs, Loaded, ToleranceArgs};
use crate::output::{Outcome, Output, Status};
use crate::recording;

/// How many hypotheses the recording shows.
const RECORDED_HYPOTHESES: usize = 3;

/// tf2's default cache, seconds, for a bag input without --cache.
const DEFAULT_CACHE_S: f64 = 10.0;

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Points: give --point and --expect once per known point, in the same order (the k-th \
--expect belongs to the k-th --point). --observed is optional: give it for no point (the \
stored chain reproduces the failure) or for every point (the k-th --observed belongs to \
the k-th --point); any other count is refused.

A ROS 2 bag (.mcap, .db3 or a rosbag2 directory) is diagnosed against the tree it holds at \
--at: a time inside the bag's stamp range is a stamp (the chain is looked up at it); a time \
outside it but inside the log-time range is a log time (the tree is what was logged up to \
it, looked up at the latest common time); `latest` is the end of the bag; --clock forces \
one reading. Bags are metres and REP 103.

Exit status: 0 when every point lands within the tolerance (no diagnosis), 1 when there \
is a diagnosis (explained or not), 2 on bad input (a time in neither of a bag's ranges).")]
pub struct Args {
    #[command(flatten)]
    input: InputArgs,
    /// The frame the expected points are in.
    #[arg(long)]
    target: String,
    /// The frame the points are given in.
    #[arg(long)]
    source: String,
    /// When the failing program evaluated the chain: `latest`, seconds or nanoseconds
    /// (`1500000000ns`). For a bag: a stamp or a log time of the bag (see below).
    #[arg(long, value_name = "T", default_value = "latest", value_parser = parse_time)]
    at: LookupTime,
    /// For a bag: read --at as a header stamp or as a log time, instead of choosing by
    /// the bag's ranges.
    #[arg(long, value_name = "CLOCK", value_parser = ["stamp", "log"])]
    clock: Option<String>,
    /// For a bag: the history each dynamic edge keeps behind its newest stamp, seconds
    /// (tf2's cache; 10 when not given).
    #[arg(long, value_name = "SECONDS")]
    cache: Option<f64>,
    /// A known point in the source frame, metres: `X,Y,Z`. Repeat for more points.
    #[arg(long = "point", value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true, required = true)]
    points: Vec<[f64; 3]>,
    /// Where the k-th point really is in the target frame, metres: `X,Y,Z`. One per
    /// --point.
    #[arg(long = "expect", value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true, required = true)]
    expects: Vec<[f64; 3]>,
    /// Where the failing program put the k-th point in the target frame, metres:
    /// `X,Y,Z`. None, or one per --point.
    #[arg(long = "observed", value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    observed: Vec<[f64; 3]>,
    /// A point within this distance of where it should be is right (metres).
    #[arg(long, value_name = "M", default_value_t = 0.02)]
    tolerance: f64,
    /// How many hypotheses to report (at least 1).
    #[arg(long, value_name = "N", default_value_t = 5)]
    top: usize,
    /// The checks that break ties between hypotheses judge each edge with these.
    #[command(flatten)]
    judged: ToleranceArgs,
}

impl Args {
    /// The known points, pairing the k-th --point with the k-th --expect and --observed.
    fn known_points(&self) -> anyhow::Result<Vec<KnownPoint>> {
        if self.top == 0 {
            anyhow::bail!("--top 0 would report nothing: give at least 1");
        }
        let n = self.points.len();
        if self.expects.len() != n {
            anyhow::bail!(
                "{n} --point but {} --expect: give one --expect per --point, in the same order",
                self.expects.len()
            );
        }
        if !self.observed.is_empty() && self.observed.len() != n {
            anyhow::bail!(
                "{n} --point but {} --observed: give --observed for no point or for every point, in the same order",
                self.observed.len()
            );
        }
        Ok(self
            .points
            .iter()
            .zip(&self.expects)
            .enumerate()
            .map(|(k, (&point, &expect))| {
                let known = KnownPoint::new(point, expect);
                match self.observed.get(k) {
                    Some(&observed) => known.observed(observed),
                    None => known,
                }
            })
            .collect())
    }

    /// The bag's tree at --at as a tree file's `Loaded`, with how the time was read, when
    /// the input is a bag; `None` for a tree file or URDF.
    fn load_bag(&self) -> anyhow::Result<Option<(Loaded, BagRead)>> {
        let path = &self.input.file;
        if !is_bag(path, self.input.format.as_deref()) {
            if self.clock.is_some() {
                anyhow::bail!("--clock applies to a bag input only");
            }
            if self.cache.is_some() {
                anyhow::bail!("--cache applies to a bag input only");
            }
            return Ok(None);
        }
        if self.input.joints.is_some() || !self.input.joint.is_empty() {
            anyhow::bail!(
                "{}: --joints and --joint apply to a URDF input only",
                path.display()
            );
        }
        let cache_s = self.cache.unwrap_or(DEFAULT_CACHE_S);
        if !(cache_s.is_finite() && cache_s > 0.0) {
            anyhow::bail!("--cache {cache_s}: expected a positive number of seconds");
        }
        let options = TreeAtOptions {
            cache_window_ns: (cache_s * 1e9).round() as i64,
            clock: match self.clock.as_deref() {
                Some("stamp") => Some(BagClock::Stamp),
                Some("log") => Some(BagClock::Log),
                _ => None,
            },
            ..TreeAtOptions::default()
        };
        let BagTree {
            tree,
            time,
            samples,
            refused,
        } = frame_audit::bag::tree_at(path, self.at, &options)?;
        let read = BagRead {
            time,
            samples,
            refused,
        };
        let loaded = Loaded {
            name: path.display().to_string(),
            file: tree_file_of(&tree),
            // How the time was read goes into the recording's findings panel as an info
            // line (no problem: it changes no exit status).
            findings: vec![FileFinding {
                check: "bag_time",
                severity: Severity::Info,
                parent: None,
                child: None,
                measured: 0.0,
                threshold: 0.0,
                message: bag_text(&path.display().to_string(), &read, None),
            }],
            tree,
            refused: Vec::new(),
        };
        Ok(Some((loaded, read)))
    }

    pub fn run(self, out: &Output) -> Outcome {
        let points = self.known_points()?;
        let (loaded, bag) = match self.load_bag()? {
            Some((loaded, bag)) => (loaded, Some(bag)),
            None => (self.input.load()?, None),
        };
        let at = bag.as_ref().map_or(self.at, |b| b.time.lookup_time());
        let checks = self.judged.tolerances()?;
        let recorder = recording::open_diagnosis(out, &loaded, &checks)?;
        let query = Query::new(self.target.as_str(), self.source.as_str(), at)?;
        let options = Options {
            tolerance_m: self.tolerance,
            max_hypotheses: self.top,
            checks,
            ..Options::default()
        };
        let diagnosis = diagnose::diagnose(
            &loaded.tree,
            &query,
            &points,
            &provenance(&loaded.file),
            &options,
        )
        .with_context(|| format!("{}: cannot diagnose", loaded.name))?;
        match (&bag, out.json) {
            (None, true) => println!("{}", serde_json::to_string(&diagnosis)?),
            (None, false) => print!("{diagnosis}"),
            (Some(bag), true) => {
                let mut json = serde_json::to_value(&diagnosis)?;
                json["bag"] = bag_json(bag, diagnosis.query)?;
                println!("{json}");
            }
            (Some(bag), false) => {
                println!("{}", bag_text(&loaded.name, bag, Some(diagnosis.query)));
                print!("{diagnosis}");
            }
        }
        recording::diagnosis(&recorder, &loaded.tree, &diagnosis, RECORDED_HYPOTHESES)?;
        recording::finish(&recorder, out)?;
        Ok(if diagnosis.chain_is_correct() {
            Status::Clean
        } else {
            Status::Findings
        })
    }
}

/// How a bag's time was read, and what its tree holds (the tree itself goes to `Loaded`).
struct BagRead {
    time: BagTime,
    samples: usize,
    refused: Vec<RefusedSample>,
}

/// Whether `path` is a ROS 2 bag: a directory, or an `.mcap` or `.db3` file, unless
/// --format names a tree file format.
fn is_bag(path: &Path, format: Option<&str>) -> bool {
    if format.is_some() {
        return false;
    }
    path.is_dir()
        || path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("mcap") || e.eq_ignore_ascii_case("db3"))
}

/// The bag's tree as a tree file: every edge in metres with the samples the tree holds,
/// rotations as ROS messages give them (`quat_xyzw`, so the quaternion-order mistakes are
/// tried), for the recording and the provenance.
fn tree_file_of(tree: &frame_audit::tree::FrameTree) -> TreeFile {
    let edges = tree
        .export_edges()
        .into_iter()
        .map(|edge| EdgeEntry {
            parent: edge.parent.as_str().to_owned(),
            child: edge.child.as_str().to_owned(),
            is_static: edge.is_static,
            unit: LengthUnit::Meter,
            authority: None,
            samples: edge
                .samples
                .iter()
                .map(|(stamp, pose)| SampleEntry {
                    stamp: *stamp,
                    stamp_given_in: StampForm::Nanoseconds,
                    pose: PoseEntry::quat_xyzw(pose.rotation_xyzw, pose.translation_m),
                })
                .collect(),
            composed_from: None,
            uncertainty: None,
        })
        .collect();
    TreeFile {
        frames: Vec::new(),
        edges,
    }
}

/// `bag run.mcap: 1700000002.000000000s read as a stamp (inside ...); looked up at ...`,
/// and what the tree refused; `query` is the stamp the diagnosis used, once known.
fn bag_text(name: &str, bag: &BagRead, query: Option<Stamp>) -> String {
    let at = bag.time.at_ns.map_or_else(
        || "latest".to_owned(),
        |ns| Stamp::from_nanos(ns).to_string(),
    );
    let lookup = match (query, bag.time.lookup_ns) {
        (Some(stamp), _) => stamp.to_string(),
        (None, Some(ns)) => Stamp::from_nanos(ns).to_string(),
        (None, None) => "the latest common time".to_owned(),
    };
    let mut text = format!(
        "bag {name}: {at} read as a {} ({}); looked up at {lookup}; {} sample(s) in the tree",
        bag.time.clock.name(),
        bag.time.reason,
        bag.samples
    );
    if let Some(first) = bag.refused.first() {
        text.push_str(&format!(
            ", {} refused (first: {} -> {} at {}: {})",
            bag.refused.len(),
            first.parent,
            first.child,
            Stamp::from_nanos(first.stamp_ns),
            first.reason
        ));
    }
    text
}

/// The `"bag"` object of the JSON: the clock, why, both ranges, the stamp looked up at.
fn bag_json(bag: &BagRead, query: Stamp) -> anyhow::Result<serde_json::Value> {
    Ok(serde_json::json!({
        "clock": bag.time.clock,
        "at_ns": bag.time.at_ns,
        "lookup_ns": query.nanos(),
        "reason": bag.time.reason,
        "stamp_range_ns": bag.time.stamp_range_ns,
        "log_range_ns": bag.time.log_range_ns,
        "samples": bag.samples,
        "refused": serde_json::to_value(&bag.refused)?,
    }))
}

/// What a tree file (or a URDF read as one) says about where each edge's numbers came
/// from, for the diagnosis:
/// - the rotation form, when every sample of the edge was written in the same one:
///   `quat_xyzw` / `quat_wxyz` give the quaternion order; `matrix` gives a matrix;
///   `rpy` / `rpy_deg` give the numbers as written with their unit, but only for an edge
///   with one value (the numbers of a moving edge change from sample to sample); an
///   `axis_angle`, a moving roll-pitch-yaw edge or mixed forms give none;
/// - `composed_from`, its two factors in the edge's unit (left out when a factor cannot
///   be built; `check` reports that).
fn provenance(file: &TreeFile) -> Provenance {
    let mut provenance = Provenance::new();
    for edge in &file.edges {
        let entry = EdgeProvenance {
            rotation: rotation_form(edge),
            composed_from: composition(edge),
        };
        if entry == EdgeProvenance::default() {
            continue;
        }
        // A frame name the tree accepted is not empty; a refused one has no edge to
        // diagnose.
        let _ = provenance.insert(edge.parent.as_str(), edge.child.as_str(), entry);
    }
    provenance
}

fn rotation_form(edge: &EdgeEntry) -> Option<RotationForm> {
    let mut forms = edge.samples.iter().map(|s| match s.pose.rotation {
        Rotation::QuatXyzw(_) => Some(RotationForm::Quaternion {
            order: QuaternionOrder::Xyzw,
        }),
        Rotation::QuatWxyz(_) => Some(RotationForm::Quaternion {
            order: QuaternionOrder::Wxyz,
        }),
        Rotation::Rpy(values) => Some(RotationForm::Rpy {
            values,
            unit: AngleUnit::Rad,
        }),
        Rotation::RpyDeg(values) => Some(RotationForm::Rpy {
            values,
            unit: AngleUnit::Deg,
        }),
        Rotation::Matrix3(_) | Rotation::Matrix4(_) => Some(RotationForm::Matrix),
        Rotation::AxisAngle { .. } => None,
    });
    let first = forms.next()??;
    if edge.samples.len() > 1 && matches!(first, RotationForm::Rpy { .. }) {
        return None;
    }
    forms.all(|f| f.as_ref() == Some(&first)).then_some(first)
}

fn composition(edge: &EdgeEntry) -> Option<Composition> {
    let [first, second] = edge.composed_from.as_ref()?;
    let pose = |entry: &PoseEntry| -> Option<Pose> {
        let t = entry
            .transform(
                &edge.parent,
                &edge.child,
                edge.unit,
                Stamp::ZERO,
                edge.is_static,
                None,
            )
            .ok()?;
        let m = t.translation_m();
        Some(Pose {
            rotation_xyzw: t.quat_xyzw().ok()?,
            translation_m: [m.x, m.y, m.z],
        })
    };
    Some(Composition {
        first: pose(first)?,
        second: pose(second)?,
    })
}
