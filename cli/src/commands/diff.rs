//! `frame-audit diff A B`: what changed between two robots' trees ([`frame_audit::diff`]).
//! Each side is a tree file, a URDF (with its own joint values), a bag or a recording.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use frame_audit::diff::{
    self, DiffOptions, Difference, DifferenceKind, SideEdge, SideKind, SideValue, TreeSide,
};
use frame_audit::tree::LookupTime;
use serde::Serialize;

use super::parse_time;
use crate::answer::to_json;
use crate::input::InputArgs;
use crate::output::{Outcome, Output, Status};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Each side is a tree file (.yaml, .yml, .json), a URDF (.urdf), a ROS 2 bag (.mcap, .db3 or a \
rosbag2 directory) or a frame-audit recording (.rrd). A bag's side is its tree: static edges \
as published (the last value, and every change with its log time, shown under a difference's \
line on that edge), dynamic edges with their rate, mean \
delay, longest gap and translation range; with --at (or --left-at, --right-at) also the \
dynamic edges' values at that stamp. A recording's side is the tree it shows, with the static \
values its evidence record holds.

Differences are printed one a line, most consequential first: a structural change on a path \
between two frames both sides name (error), then the others (warn), then what is only worth \
knowing (info: frames a driver publishes that a URDF lacks).

Exit status: 0 when the two trees are equal within the tolerances (info lines aside), 1 when \
they differ, 2 on bad input.")]
pub struct Args {
    /// The left side: the run that worked, the nominal robot.
    left: PathBuf,
    /// The right side: the run that failed, the calibrated robot.
    right: PathBuf,
    /// The left URDF's joint values: a YAML or JSON map `name: value`.
    #[arg(long = "left-joints", value_name = "FILE")]
    left_joints: Option<PathBuf>,
    /// A left URDF joint value, `NAME=VALUE` (repeatable, wins over --left-joints).
    #[arg(long = "left-joint", value_name = "NAME=VALUE")]
    left_joint: Vec<String>,
    /// The right URDF's joint values: a YAML or JSON map `name: value`.
    #[arg(long = "right-joints", value_name = "FILE")]
    right_joints: Option<PathBuf>,
    /// A right URDF joint value, `NAME=VALUE` (repeatable, wins over --right-joints).
    #[arg(long = "right-joint", value_name = "NAME=VALUE")]
    right_joint: Vec<String>,
    /// Compare the dynamic edges' values at this stamp too, on both sides: `latest`,
    /// seconds (1.5) or nanoseconds (1500000000ns).
    #[arg(long, value_parser = parse_time, allow_hyphen_values = true)]
    at: Option<LookupTime>,
    /// The left side's time, instead of --at.
    #[arg(long = "left-at", value_parser = parse_time, allow_hyphen_values = true)]
    left_at: Option<LookupTime>,
    /// The right side's time, instead of --at.
    #[arg(long = "right-at", value_parser = parse_time, allow_hyphen_values = true)]
    right_at: Option<LookupTime>,
    /// A move within this many millimetres is no difference.
    #[arg(
        long = "tolerance-mm",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    tolerance_mm: f64,
    /// A turn within this many degrees is no difference.
    #[arg(
        long = "tolerance-deg",
        default_value_t = 0.1,
        allow_hyphen_values = true
    )]
    tolerance_deg: f64,
    /// A rate, delay or longest gap within this ratio (larger over smaller) is no
    /// difference.
    #[arg(long = "rate-ratio", default_value_t = 1.5, allow_hyphen_values = true)]
    rate_ratio: f64,
    /// Another tf2_msgs/msg/TFMessage topic to read from a bag besides /tf and /tf_static
    /// (repeat it).
    #[arg(long = "topic")]
    topics: Vec<String>,
}

/// One side as the JSON names it.
#[derive(Serialize)]
struct SideName {
    path: String,
    kind: &'static str,
}

#[derive(Serialize)]
struct Answer<'a> {
    left: SideName,
    right: SideName,
    equal: bool,
    differences: &'a [Difference],
}

/// What a path holds, from its extension or its first bytes.
fn kind_of(path: &Path) -> anyhow::Result<SideKind> {
    if path.is_dir() {
        return Ok(SideKind::Bag);
    }
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match extension.as_str() {
        "yaml" | "yml" | "json" => return Ok(SideKind::TreeFile),
        "urdf" => return Ok(SideKind::Urdf),
        "mcap" | "db3" => return Ok(SideKind::Bag),
        "rrd" => return Ok(SideKind::Recording),
        _ => {}
    }
    let mut head = [0_u8; 16];
    let read = std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read(&mut f, &mut head))
        .with_context(|| format!("{}: cannot be read", path.display()))?;
    let head = &head[..read];
    if head.starts_with(b"\x89MCAP") || head.starts_with(b"SQLite format 3\0") {
        Ok(SideKind::Bag)
    } else if head.starts_with(b"RRF2") {
        Ok(SideKind::Recording)
    } else {
        anyhow::bail!(
            "{}: not a tree file (.yaml, .yml, .json), a URDF (.urdf), a bag (.mcap, .db3, a \
             rosbag2 directory) or a recording (.rrd)",
            path.display()
        )
    }
}

/// One side's flags.
struct SideArgs<'a> {
    path: &'a Path,
    joints: Option<&'a PathBuf>,
    joint: &'a [String],
    at: Option<LookupTime>,
    /// The name the flags have on this side (`left`, `right`), for the messages.
    name: &'static str,
}

impl Args {
    fn options(&self) -> anyhow::Result<DiffOptions> {
        let mut options = DiffOptions::default();
        options.tolerance_mm = self.tolerance_mm;
        options.tolerance_deg = self.tolerance_deg;
        options.rate_ratio = self.rate_ratio;
        options.validate()?;
        Ok(options)
    }

    fn load(&self, side: &SideArgs<'_>) -> anyhow::Result<(TreeSide, Vec<String>)> {
        let kind = kind_of(side.path)?;
        let shown = side.path.display();
        if kind != SideKind::Urdf && (side.joints.is_some() || !side.joint.is_empty()) {
            anyhow::bail!(
                "{shown}: --{0}-joints and --{0}-joint apply to a URDF only",
                side.name
            );
        }
        match kind {
            SideKind::TreeFile | SideKind::Urdf => {
                let input = InputArgs {
                    file: side.path.to_owned(),
                    format: None,
                    joints: side.joints.cloned(),
                    joint: side.joint.to_vec(),
                };
                let loaded = input.load()?;
                Ok((TreeSide::from_tree(&loaded.tree, kind, side.at), Vec::new()))
            }
            SideKind::Bag => self.load_bag(side),
            SideKind::Recording => load_recording(side),
        }
    }

    fn load_bag(&self, side: &SideArgs<'_>) -> anyhow::Result<(TreeSide, Vec<String>)> {
        let mut options = frame_audit::bag::BagOptions::default();
        options.extra_topics = self.topics.clone();
        let (tree, _report) = diff::read_bag(side.path, side.at, &options)?;
        if tree.edges.is_empty() {
            anyhow::bail!("{}: the bag holds no transform", side.path.display());
        }
        Ok((tree, Vec::new()))
    }
}

#[cfg(feature = "rerun")]
fn load_recording(side: &SideArgs<'_>) -> anyhow::Result<(TreeSide, Vec<String>)> {
    let recording = super::inspect::read_recording_quietly(side.path)?;
    if recording.kind == frame_audit::inspect::RecordingKind::Diff {
        // It draws two trees and holds no edge rows: as a side it would be an empty tree.
        anyhow::bail!(
            "{}: {}, which holds no tree of its own: diff the inputs it was made from",
            side.path.display(),
            recording.kind.describe()
        );
    }
    let mut warnings = Vec::new();
    if let Some(t) = &recording.truncation {
        warnings.push(format!(
            "{} is truncated: {} ({} of {} bytes read); compared what was read",
            side.path.display(),
            t.reason,
            t.read_bytes,
            t.total_bytes
        ));
    }
    if side.at.is_some() {
        warnings.push(format!(
            "{}: a recording holds no dynamic value at a chosen time; --{}-at is not used \
             on this side",
            side.path.display(),
            side.name
        ));
    }
    // A bag audit's recording has no evidence record: its edges are compared without
    // their values.
    let evidence = recording.evidence_record(side.path).ok();
    Ok((
        TreeSide::from_recording(&recording, evidence.as_ref()),
        warnings,
    ))
}

#[cfg(not(feature = "rerun"))]
fn load_recording(side: &SideArgs<'_>) -> anyhow::Result<(TreeSide, Vec<String>)> {
    anyhow::bail!(
        "{}: reading a recording needs frame-audit built with the `rerun` feature",
        side.path.display()
    )
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        let options = self.options()?;
        let left_args = SideArgs {
            path: &self.left,
            joints: self.left_joints.as_ref(),
            joint: &self.left_joint,
            at: self.left_at.or(self.at),
            name: "left",
        };
        let right_args = SideArgs {
            path: &self.right,
            joints: self.right_joints.as_ref(),
            joint: &self.right_joint,
            at: self.right_at.or(self.at),
            name: "right",
        };
        let (left, mut warnings) = self.load(&left_args)?;
        let (right, right_warnings) = self.load(&right_args)?;
        warnings.extend(right_warnings);
        for (path, side) in [(&self.left, &left), (&self.right, &right)] {
            for dropped in &side.dropped {
                let kept = side
                    .edges
                    .get(&dropped.child)
                    .map_or("", |e| e.parent.as_str());
                warnings.push(format!(
                    "{}: {} is published under a second parent or kind too ({} -> {}, {}); \
                     compared as {kept} -> {} only (see `frame-audit bag`)",
                    path.display(),
                    dropped.child,
                    dropped.parent,
                    dropped.child,
                    dropped.kind.name(),
                    dropped.child
                ));
            }
        }
        let differences = diff::trees(&left, &right, &options);
        let equal = !differences
            .iter()
            .any(|d| d.severity >= frame_audit::check::Severity::Warn);
        let name = |path: &Path, side: &TreeSide| SideName {
            path: path.display().to_string(),
            kind: side.kind.name(),
        };
        if out.json {
            println!(
                "{}",
                to_json(&Answer {
                    left: name(&self.left, &left),
                    right: name(&self.right, &right),
                    equal,
                    differences: &differences,
                })
            );
        } else {
            print_text(
                out,
                (&self.left, &left),
                (&self.right, &right),
                &differences,
                &options,
            );
        }
        if let Some(rrd) = &out.rrd {
            record(
                rrd,
                (&self.left, &left),
                (&self.right, &right),
                &differences,
            )?;
            eprintln!("recording: {}", rrd.display());
        }
        for warning in &warnings {
            eprintln!("warning: {warning}");
        }
        Ok(if equal {
            Status::Clean
        } else {
            Status::Findings
        })
    }
}

#[cfg(feature = "rerun")]
fn record(
    rrd: &Path,
    left: (&Path, &TreeSide),
    right: (&Path, &TreeSide),
    differences: &[Difference],
) -> anyhow::Result<()> {
    super::diff_view::record(rrd, left, right, differences)
}

#[cfg(not(feature = "rerun"))]
fn record(
    _rrd: &Path,
    _left: (&Path, &TreeSide),
    _right: (&Path, &TreeSide),
    _differences: &[Difference],
) -> anyhow::Result<()> {
    anyhow::bail!("--rrd needs frame-audit built with the `rerun` feature")
}

fn print_text(
    out: &Output,
    left: (&Path, &TreeSide),
    right: (&Path, &TreeSide),
    differences: &[Difference],
    options: &DiffOptions,
) {
    println!(
        "diff {} ({}, {} edges) -> {} ({}, {} edges)",
        left.0.display(),
        left.1.kind.name(),
        left.1.edges.len(),
        right.0.display(),
        right.1.kind.name(),
        right.1.edges.len()
    );
    if differences.is_empty() {
        println!(
            "equal within {} mm, {} deg and a rate ratio of {}",
            options.tolerance_mm, options.tolerance_deg, options.rate_ratio
        );
        return;
    }
    // Each side's edge once, under the first line about it.
    let mut shown = std::collections::BTreeSet::new();
    for d in differences {
        let severity = out.severity(d.severity, &d.severity.to_string());
        println!("{severity} {}: {}", out.bold(d.kind.name()), d.message);
        // A renamed child has its new name on the right.
        let right_child = match (&d.kind, &d.right) {
            (DifferenceKind::Renamed, Some(SideValue::Text(name))) => name.as_str(),
            _ => d.child.as_str(),
        };
        for (name, side, child) in [
            ("left", left.1, d.child.as_str()),
            ("right", right.1, right_child),
        ] {
            if let Some(edge) = side.edges.get(child)
                && !edge.static_history.is_empty()
                && shown.insert((name, child))
            {
                print_static_history(name, edge);
            }
        }
    }
}

/// A bag's log time, exactly: seconds and nanoseconds.
fn log_time(ns: i64) -> String {
    format!(
        "{}.{:09} s",
        ns.div_euclid(1_000_000_000),
        ns.rem_euclid(1_000_000_000)
    )
}

/// A static edge that changed while the bag published it: its first value and each
/// change, with their log times.
fn print_static_history(side: &str, edge: &SideEdge) {
    println!(
        "    {side}: {} -> {} changed {} while published{}:",
        edge.parent,
        edge.child,
        if edge.static_changes == 1 {
            "once".to_owned()
        } else {
            format!("{} times", edge.static_changes)
        },
        edge.authority
            .as_deref()
            .map(|a| format!(" on {a}"))
            .unwrap_or_default()
    );
    for (i, published) in edge.static_history.iter().enumerate() {
        let [x, y, z] = published.value.translation_m;
        let [qx, qy, qz, qw] = published.value.rotation_xyzw;
        println!(
            "      {:<5} log time {}: [{x:.4}, {y:.4}, {z:.4}] m, xyzw [{qx:.5}, {qy:.5}, {qz:.5}, \
             {qw:.5}]",
            if i == 0 { "first" } else { "then" },
            log_time(published.log_time_ns)
        );
    }
    if edge.static_history_dropped > 0 {
        println!(
            "      and {} more changes (counted, not kept)",
            edge.static_history_dropped
        );
    }
}
