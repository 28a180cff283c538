//! The audit commands, one file each. A command is an `Args` struct with a
//! `run(self, &Output) -> Outcome`; adding one is a new file here plus its `mod` line, its
//! variant and its match arm below.

use crate::output::{Outcome, Output};

mod bag;
mod check;
mod compare;
mod diagnose;
mod diff;
#[cfg(feature = "rerun")]
mod diff_view;
mod evidence_file;
mod export;
#[cfg(feature = "rerun")]
mod inspect;
mod lookup;
mod perturb;
#[cfg(feature = "rerun")]
mod replay;
mod trace;
mod tree;

#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Every check over every edge and chain of the robot; findings grouped by edge.
    /// Exit 0 when nothing reaches a warning, 1 on a warning or an error, 2 on bad input.
    Check(check::Args),
    /// `TARGET_from_SOURCE` like tf2_echo: translation, quaternion, roll-pitch-yaw, the
    /// 4x4 matrix and the chain of edges; or many lookups from a JSON-lines file.
    Lookup(lookup::Args),
    /// A point pushed through a lookup hop by hop, and its residual against the expected
    /// point.
    Trace(trace::Args),
    /// The tree as indented text, Graphviz DOT or tf2-style YAML.
    Tree(tree::Args),
    /// Audit ROS 2 bags (MCAP, sqlite3 .db3, rosbag2 directories) for every frame problem:
    /// exit 0 when nothing reaches warning, 1 otherwise, 2 on a file that cannot be read.
    Bag(bag::Args),
    /// Names the edge and the mistake that best explain known points landing in the wrong
    /// place, ranked with the alternatives. Exit 0 when the chain is correct, 1 on a
    /// diagnosis (explained or not), 2 on bad input.
    Diagnose(diagnose::Args),
    /// How much each edge's uncertainty and a latency move a point: closed-form
    /// sensitivities ranked, a seeded Monte Carlo run, the latency's move. Exit 0 when
    /// computed, 1 when the tree cannot answer the lookup, 2 on bad input.
    Perturb(perturb::Args),
    /// What a recording (.rrd) holds: frames, edges, lookups, findings grouped by check and
    /// edge, the first faulty hop of each failing lookup. Exit 0 when clean, 1 on a
    /// warning or an error, 2 on a file that is not a frame-audit recording or is truncated.
    /// What changed between two robots' trees (tree files, URDFs, bags, recordings), one
    /// line per difference with its numbers, most consequential first. Exit 0 when equal
    /// within the tolerances, 1 when they differ, 2 on bad input.
    Diff(diff::Args),
    #[cfg(feature = "rerun")]
    Inspect(inspect::Args),
    /// Whether two runs (evidence JSON or recordings) were made on the same inputs and
    /// configuration, and how their outputs and findings differ. Exit 0 when equal, 1
    /// when they differ, 2 on bad input.
    Compare(compare::Args),
    /// Re-runs the exact case of an evidence record (.json) or recording (.rrd): the
    /// recorded edges, the same lookups and checks (with other tolerances if given), into a
    /// new recording. Exit 0 when it reproduces, 1 when it differs, 2 on bad input.
    #[cfg(feature = "rerun")]
    Replay(replay::Args),
    /// Hands the case of an evidence record (.json) or recording (.rrd) to tf2 and SciPy
    /// (`--tf2 case.py`, a script comparing one point and one direction per lookup) and to
    /// `ros2 bag play` (`--mcap case.mcap`). Exit 0 when written, 2 on bad input.
    Export(export::Args),
}

impl Command {
    pub fn run(self, out: &Output) -> Outcome {
        match self {
            Command::Check(args) => args.run(out),
            Command::Lookup(args) => args.run(out),
            Command::Trace(args) => args.run(out),
            Command::Tree(args) => args.run(out),
            Command::Bag(args) => args.run(out),
            Command::Diagnose(args) => args.run(out),
            Command::Perturb(args) => args.run(out),
            Command::Diff(args) => args.run(out),
            #[cfg(feature = "rerun")]
            Command::Inspect(args) => args.run(out),
            Command::Compare(args) => args.run(out),
            #[cfg(feature = "rerun")]
            Command::Replay(args) => args.run(out),
            Command::Export(args) => args.run(out),
        }
    }
}

/// Parses a time: `latest`, integer nanoseconds with `ns` (`1500000000ns`), or seconds
/// (`1.5`).
pub fn parse_time(text: &str) -> Result<frame_audit::tree::LookupTime, String> {
    use frame_audit::Stamp;
    use frame_audit::tree::LookupTime;
    let text = text.trim();
    if text == "latest" {
        return Ok(LookupTime::Latest);
    }
    if let Some(ns) = text.strip_suffix("ns") {
        return ns
            .trim()
            .parse::<i64>()
            .map(|ns| LookupTime::At(Stamp::from_nanos(ns)))
            .map_err(|_| format!("{text:?}: expected integer nanoseconds before `ns`"));
    }
    match text.parse::<f64>() {
        Ok(s) => Stamp::from_secs_f64(s).map(LookupTime::At).map_err(|e| {
            format!("{text:?}: {e}; expected `latest`, seconds (1.5) or nanoseconds (1500000000ns)")
        }),
        Err(_) => Err(format!(
            "{text:?}: expected `latest`, seconds (1.5) or nanoseconds (1500000000ns)"
        )),
    }
}

/// Parses `X,Y,Z` (metres).
pub fn parse_point(text: &str) -> Result<[f64; 3], String> {
    let values: Result<Vec<f64>, _> = text.split(',').map(|v| v.trim().parse::<f64>()).collect();
    match values {
        Ok(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => Ok([v[0], v[1], v[2]]),
        _ => Err(format!(
            "{text:?}: expected three finite numbers X,Y,Z (metres)"
        )),
    }
}
