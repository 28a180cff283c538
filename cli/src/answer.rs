//! The JSON shapes the commands share: error kinds and lookup answers.

use frame_audit::Transform;
use frame_audit::tree::{HopDirection, HopSamples, LookupTrace, Side, TreeError};
use serde::Serialize;

/// Reports a lookup the tree could not answer: the error object on stdout with `--json`,
/// else one line on stderr that starts with `what` ("lookup failed").
pub fn print_tree_error(out: &crate::output::Output, what: &str, error: &TreeError) {
    if out.json {
        println!("{}", error_json(error_kind(error), &error.to_string()));
    } else {
        eprintln!(
            "{}: {error}",
            out.severity(frame_audit::check::Severity::Error, what)
        );
    }
}

/// The kind of a tree error, as the JSON output names it.
pub fn error_kind(error: &TreeError) -> &'static str {
    match error {
        TreeError::UnknownFrame { .. } => "unknown_frame",
        TreeError::NoPath { .. } => "no_path",
        TreeError::Extrapolation {
            side: Side::Past, ..
        } => "extrapolation_past",
        TreeError::Extrapolation {
            side: Side::Future, ..
        } => "extrapolation_future",
        TreeError::NoData { .. } => "no_data",
        _ => "invalid_input",
    }
}

/// `{"ok": false, "error": {"kind": .., "message": ..}}`.
pub fn error_json(kind: &str, message: &str) -> String {
    to_json(&ErrorAnswer {
        ok: false,
        error: ErrorBody { kind, message },
    })
}

/// One line of JSON, fields in declaration order. The shapes here hold only strings and
/// numbers, which always serialize.
pub fn to_json(value: &impl Serialize) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

#[derive(Serialize)]
struct ErrorAnswer<'a> {
    ok: bool,
    error: ErrorBody<'a>,
}

#[derive(Serialize)]
struct ErrorBody<'a> {
    kind: &'a str,
    message: &'a str,
}

/// What every successful lookup answer holds, in this order.
#[derive(Serialize)]
struct ShortAnswer<'a> {
    ok: bool,
    target: &'a str,
    source: &'a str,
    translation_m: [f64; 3],
    quat_xyzw: [f64; 4],
    stamp_ns: i64,
}

/// A single lookup's answer: the short one, then roll-pitch-yaw, the matrix, the chain.
#[derive(Serialize)]
struct FullAnswer<'a> {
    #[serde(flatten)]
    short: ShortAnswer<'a>,
    rpy_rad: [f64; 3],
    rpy_deg: [f64; 3],
    matrix: [[f64; 4]; 4],
    chain: &'a [ChainHop],
}

/// One hop of a lookup's chain, for JSON.
#[derive(Debug, Serialize)]
pub struct ChainHop {
    pub parent: String,
    pub child: String,
    /// `up` applies `parent_from_child`, `down` its inverse.
    pub direction: &'static str,
    pub unit: String,
    #[serde(rename = "static")]
    pub is_static: bool,
    pub authority: Option<String>,
    /// The time the hop was evaluated at.
    pub stamp_ns: i64,
    /// `static`, `exact` or `interpolated`.
    pub samples: &'static str,
    /// The stamps interpolated between, for an interpolated hop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub between_ns: Option<[i64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
}

pub fn chain_of(trace: &LookupTrace) -> Vec<ChainHop> {
    trace
        .hops
        .iter()
        .map(|hop| {
            let (samples, between_ns, factor) = match hop.samples {
                HopSamples::Static { .. } => ("static", None, None),
                HopSamples::Exact { .. } => ("exact", None, None),
                HopSamples::Between {
                    earlier,
                    later,
                    factor,
                    ..
                } => (
                    "interpolated",
                    Some([earlier.nanos(), later.nanos()]),
                    Some(factor),
                ),
            };
            ChainHop {
                parent: hop.parent.as_str().to_owned(),
                child: hop.child.as_str().to_owned(),
                direction: match hop.direction {
                    HopDirection::Up => "up",
                    HopDirection::Down => "down",
                },
                unit: hop.unit.symbol().to_owned(),
                is_static: hop.is_static,
                authority: hop.authority.as_deref().map(str::to_owned),
                stamp_ns: hop.stamp.nanos(),
                samples,
                between_ns,
                factor,
            }
        })
        .collect()
}

fn short_of(transform: &Transform) -> ShortAnswer<'_> {
    let t = transform.translation_m();
    ShortAnswer {
        ok: true,
        target: transform.into_frame().as_str(),
        source: transform.from_frame().as_str(),
        translation_m: [t.x, t.y, t.z],
        quat_xyzw: transform.quat_xyzw().unwrap_or([0.0, 0.0, 0.0, 1.0]),
        stamp_ns: transform.stamp().nanos(),
    }
}

/// The short answer: what a `--queries` line gets.
pub fn short_answer(transform: &Transform) -> String {
    to_json(&short_of(transform))
}

/// The full answer of a single lookup: the short answer plus roll-pitch-yaw, the matrix
/// and the chain.
pub fn full_answer(transform: &Transform, chain: &[ChainHop]) -> String {
    let rpy = transform.rpy().unwrap_or([0.0; 3]);
    to_json(&FullAnswer {
        short: short_of(transform),
        rpy_rad: rpy,
        rpy_deg: rpy.map(f64::to_degrees),
        matrix: matrix_m(transform),
        chain,
    })
}

/// The homogeneous matrix with its translation in metres, row by row.
pub fn matrix_m(transform: &Transform) -> [[f64; 4]; 4] {
    let linear = transform.linear();
    let t = transform.translation_m();
    std::array::from_fn(|r| {
        if r == 3 {
            [0.0, 0.0, 0.0, 1.0]
        } else {
            [linear[(r, 0)], linear[(r, 1)], linear[(r, 2)], t[r]]
        }
    })
}
