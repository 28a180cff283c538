//! The JSON shapes the commands share: error kinds, lookup answers, and the findings on a
//! lookup's chain.

use frame_audit::check::{self, Severity, Tolerances};
use frame_audit::spec::FileFinding;
use frame_audit::tree::{HopDirection, HopSamples, LookupTime, LookupTrace, Side, TreeError};
use frame_audit::{Stamp, Transform};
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
    findings: &'a [FindingRow],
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

/// The full answer of a single lookup: the short answer plus roll-pitch-yaw, the matrix,
/// the chain and the findings on it.
pub fn full_answer(transform: &Transform, chain: &[ChainHop], findings: &[FindingRow]) -> String {
    let rpy = transform.rpy().unwrap_or([0.0; 3]);
    to_json(&FullAnswer {
        short: short_of(transform),
        rpy_rad: rpy,
        rpy_deg: rpy.map(f64::to_degrees),
        matrix: matrix_m(transform),
        chain,
        findings,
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

/// One finding on a lookup's chain, as `lookup` and `trace` report it: a line on stderr,
/// an object of the `findings` array with `--json`.
#[derive(Debug, Clone, Serialize)]
pub struct FindingRow {
    /// The check's snake_case name (`unit_plausibility`, `joint_limit`, ...).
    pub check: String,
    pub severity: Severity,
    /// The edge or chain it concerns, `a_from_b`.
    pub subject: String,
    pub message: String,
    /// The measured value and the threshold, in the unit the message states.
    pub measured: f64,
    pub threshold: f64,
}

/// The time a lookup's stamps are checked against, as the recording checks them: the time
/// asked for, or for `latest` the newest of the answer's stamp and the file's newest
/// dynamic stamp (an edge that stopped long before the others is stale at "now").
pub fn check_time(at: LookupTime, evaluated: Stamp, newest_in_file: Option<Stamp>) -> Stamp {
    match at {
        LookupTime::At(stamp) => stamp,
        LookupTime::Latest => newest_in_file.map_or(evaluated, |newest| newest.max(evaluated)),
    }
}

/// The findings on a chain (composition order), from the checks the recording runs on the
/// same lookup ([`check::audit_chain`]: every edge check on every hop, mixed units, and
/// given a query time the stamps). One way to judge a chain.
pub fn chain_findings(
    chain: &[Transform],
    query: Option<Stamp>,
    tolerances: &Tolerances,
) -> Vec<FindingRow> {
    if chain.is_empty() {
        return Vec::new(); // a frame looked up from itself: nothing to judge
    }
    match check::audit_chain(chain, query, tolerances) {
        Ok(findings) => findings
            .into_iter()
            .map(|f| FindingRow {
                check: f.check.name().to_owned(),
                severity: f.severity,
                subject: f.subject.name(),
                message: f.message,
                measured: f.measured,
                threshold: f.threshold,
            })
            .collect(),
        Err(e) => vec![FindingRow {
            check: "chain".to_owned(),
            severity: Severity::Error,
            subject: String::new(),
            message: e.to_string(),
            measured: 0.0,
            threshold: 0.0,
        }],
    }
}

/// What reading the file said (joint values, for a URDF) that concerns a lookup: every
/// warning (a value the user gave), and the notes about edges on the chain (a joint not
/// given, taken at its limit).
pub fn file_findings(findings: &[FileFinding], chain: &[ChainHop]) -> Vec<FindingRow> {
    findings
        .iter()
        .filter(|f| {
            f.severity >= Severity::Warn
                || chain.iter().any(|hop| {
                    f.parent.as_deref() == Some(hop.parent.as_str())
                        && f.child.as_deref() == Some(hop.child.as_str())
                })
        })
        .map(|f| FindingRow {
            check: f.check.to_owned(),
            severity: f.severity,
            subject: match (&f.parent, &f.child) {
                (Some(parent), Some(child)) => format!("{parent}_from_{child}"),
                (None, Some(frame)) => frame.clone(),
                _ => String::new(),
            },
            message: f.message.clone(),
            measured: f.measured,
            threshold: f.threshold,
        })
        .collect()
}

/// The findings, one line each on stderr (text output; `--json` carries them in the
/// answer instead).
pub fn print_findings(out: &crate::output::Output, findings: &[FindingRow]) {
    if out.json {
        return;
    }
    for f in findings {
        eprintln!(
            "{} {}: {}",
            out.severity(f.severity, &format!("{}:", f.severity)),
            f.check,
            f.message
        );
    }
}
