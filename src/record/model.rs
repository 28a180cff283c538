//! What one audited operation leaves behind, built on the calling thread after the
//! recorder's enabled branch, and turned into Rerun rows on the writer thread.
//!
//! Records hold frame ids and numbers, not strings, so building one is cheap; the only
//! strings are the findings' messages, which exist only when something was found.

use nalgebra::{Matrix3, Vector3};

use crate::check::{self, Finding, Severity, Tolerances};
use crate::evidence::FailureCategory;
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::observe::TimeTravel;
use crate::transform::{Authority, Transform};
use crate::tree::{FrameTree, HopDirection, HopSamples, LookupTime, LookupTrace, Pose};

/// What the evidence needs of a tree hop: the exact samples and values, in f64.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TreeHop {
    pub(crate) samples: HopSamples,
    /// The edge's exact value at the evaluation time.
    pub(crate) parent_from_child: Pose,
    /// The nominal tree's value of the same edge and its unit, when it holds the edge.
    pub(crate) reference: Option<(Pose, LengthUnit)>,
}

/// What the evidence needs of a tree query beyond the chain: the time asked for, time
/// travel, and the exact answer.
#[derive(Debug, Clone)]
pub(crate) struct TreeQuery {
    pub(crate) at: LookupTime,
    pub(crate) time_travel: Option<TimeTravel>,
    /// The time the chain was evaluated at (none when the lookup failed).
    pub(crate) evaluated_at: Option<Stamp>,
    /// Whether the stamps were checked (at [`ChainRecord::query`]).
    pub(crate) checks_stamps: bool,
    /// `target_from_source`, exact.
    pub(crate) answer: Option<Pose>,
}

/// One hop of an audited chain, in the order the hops are applied (source side first).
#[derive(Debug, Clone)]
pub(crate) struct HopRecord {
    /// The frame the hop maps into and the frame it maps from.
    pub(crate) into: FrameId,
    pub(crate) from: FrameId,
    /// The underlying edge, `parent_from_child` (for a tree hop it may be crossed Down).
    pub(crate) parent: FrameId,
    pub(crate) child: FrameId,
    pub(crate) direction: HopDirection,
    pub(crate) unit: LengthUnit,
    pub(crate) authority: Option<Authority>,
    pub(crate) is_static: bool,
    /// The stamp of the sample(s) used (the lookup time when interpolated).
    pub(crate) edge_stamp: Stamp,
    /// The interpolation factor, when the hop was interpolated.
    pub(crate) factor: Option<f64>,
    /// The edge's value `parent_from_child`: rotation (row-major) and translation (m).
    pub(crate) parent_from_child_rows: [[f64; 3]; 3],
    pub(crate) parent_from_child_m: [f64; 3],
    /// The probe point after this hop, in `into`, and the reference's.
    pub(crate) point_m: [f64; 3],
    pub(crate) reference_m: Option<[f64; 3]>,
    pub(crate) residual_m: Option<f64>,
    /// Where the source frame's origin and axes are, seen from `into`, after this hop.
    pub(crate) partial_origin_m: [f64; 3],
    pub(crate) partial_axes: [[f64; 3]; 3],
    /// Per-edge check values.
    pub(crate) determinant: f64,
    pub(crate) orthonormality: f64,
    pub(crate) translation_length_m: f64,
    pub(crate) age_s: Option<f64>,
    /// The exact edge, for a hop of a tree lookup.
    pub(crate) tree: Option<TreeHop>,
    /// For a chain of the caller's own audited against a reference chain: the reference
    /// transform of this hop, as given (the evidence keeps it, so a replay can rebuild it).
    pub(crate) own_reference: Option<Transform>,
}

/// An audited lookup, chain, composition or check.
#[derive(Debug, Clone)]
pub(crate) struct ChainRecord {
    pub(crate) kind: &'static str,
    pub(crate) target: FrameId,
    pub(crate) source: FrameId,
    pub(crate) query: Stamp,
    pub(crate) hops: Vec<HopRecord>,
    pub(crate) findings: Vec<Finding>,
    /// Why the operation failed, when it did (an extrapolation, an unknown frame).
    pub(crate) error: Option<String>,
    /// Whether a failure is a problem worth a log line (a `can_transform` that answers
    /// `false` is ordinary control flow: it goes to the tables only).
    pub(crate) error_is_finding: bool,
    /// How long a `lookup_wait` took.
    pub(crate) waited_ns: Option<i64>,
    /// Assigned on the calling thread so lookups and steps follow call order.
    pub(crate) lookup_seq: i64,
    pub(crate) first_step: i64,
    /// The call's place among all recorded calls (assigned when queued).
    pub(crate) call_seq: i64,
    /// A hop whose residual exceeds this departs from the reference (the nominal
    /// tolerance); the viewer draws it red.
    pub(crate) residual_tolerance_m: f64,
    /// The probe point pushed through, in the source frame.
    pub(crate) probe_m: [f64; 3],
    /// For a tree lookup: what the evidence needs of its query.
    pub(crate) tree_query: Option<Box<TreeQuery>>,
    /// The caller's category for this record's failures (assigned when queued).
    pub(crate) category: Option<FailureCategory>,
    /// For a chain of the caller's own: the time its stamps were checked at, if given.
    pub(crate) own_query: Option<Stamp>,
    /// For a known-point check: where the point is known to be in the target frame.
    pub(crate) expected_m: Option<[f64; 3]>,
}

impl ChainRecord {
    /// Notes what a tree lookup asked for: the time, and time travel's other half. A
    /// failed lookup's record gets its query this way too.
    pub(crate) fn asked(&mut self, at: LookupTime, time_travel: Option<TimeTravel>) {
        let query = self.tree_query.get_or_insert_with(|| {
            Box::new(TreeQuery {
                at,
                time_travel: None,
                evaluated_at: None,
                checks_stamps: false,
                answer: None,
            })
        });
        query.at = at;
        query.time_travel = time_travel;
    }

    pub(crate) fn worst(&self) -> Option<Severity> {
        let worst_finding = self.findings.iter().map(|f| f.severity).max();
        if self.error.is_some() && self.error_is_finding {
            return Some(Severity::Error);
        }
        worst_finding
    }

    /// Rows this record becomes at most, for the dropped-row count. Always: the lookup
    /// row, the call row, a table row per finding (and the failure's). When they change
    /// (the viewer's rows are written on change): per hop its edge, hop-table row and
    /// segment; per chain its plots, probe and summary.
    pub(crate) fn row_count(&self) -> u64 {
        let per_hop = 3 * self.hops.len();
        let per_chain = if self.hops.is_empty() { 0 } else { 7 };
        let errors = usize::from(self.error.is_some() && self.error_is_finding);
        (2 + per_hop + per_chain + errors + self.findings.len()) as u64
    }
}

/// An insert into a tree, accepted or refused.
#[derive(Debug, Clone)]
pub(crate) struct InsertRecord {
    /// The call that inserted (`set_transform`, `insert`, ...).
    pub(crate) call: &'static str,
    pub(crate) parent: FrameId,
    pub(crate) child: FrameId,
    pub(crate) unit: LengthUnit,
    pub(crate) authority: Option<Authority>,
    pub(crate) is_static: bool,
    pub(crate) stamp: Stamp,
    pub(crate) rotation_xyzw: [f64; 4],
    pub(crate) translation_m: [f64; 3],
    /// Why it was refused, and the check's finding when a check refused it.
    pub(crate) refused: Option<(String, Option<Finding>)>,
    pub(crate) lookup_seq: i64,
    pub(crate) step: i64,
    pub(crate) call_seq: i64,
    /// The caller's category for a refusal (assigned when queued).
    pub(crate) category: Option<FailureCategory>,
}

impl InsertRecord {
    pub(crate) fn row_count(&self) -> u64 {
        // At most: the call row and the edge row with its metadata, or the call row, the
        // refusal's table row and its log line.
        3
    }
}

/// A point the program logs: where it sent something, or where it ended up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PointKind {
    Target,
    Observed,
}

/// A point of the program's own, in a named frame.
#[derive(Debug, Clone)]
pub(crate) struct PointRecord {
    pub(crate) kind: PointKind,
    pub(crate) label: String,
    pub(crate) frame: FrameId,
    pub(crate) position_m: [f64; 3],
    pub(crate) stamp: Stamp,
    pub(crate) lookup_seq: i64,
    pub(crate) step: i64,
}

/// A free-form line of the program's own, or a note of the recorder's (a clear).
#[derive(Debug, Clone)]
pub(crate) struct EventRecord {
    /// A Rerun text-log level.
    pub(crate) level: &'static str,
    pub(crate) text: String,
    pub(crate) stamp: Stamp,
    /// For a tree call (a clear), the call's name: it also gets a row in the call table.
    pub(crate) call: Option<&'static str>,
    pub(crate) lookup_seq: i64,
    pub(crate) step: i64,
    pub(crate) call_seq: i64,
}

/// Findings computed elsewhere.
#[derive(Debug, Clone)]
pub(crate) struct FindingsRecord {
    pub(crate) findings: Vec<Finding>,
    pub(crate) lookup_seq: i64,
    pub(crate) step: i64,
    /// The caller's category for these findings.
    pub(crate) category: Option<FailureCategory>,
}

/// What the writer thread receives.
#[derive(Debug, Clone)]
pub(crate) enum Record {
    Chain(Box<ChainRecord>),
    Insert(Box<InsertRecord>),
    Point(Box<PointRecord>),
    Event(Box<EventRecord>),
    Findings(Box<FindingsRecord>),
}

impl Record {
    /// Numbers a call's record (tree calls, compositions, checks) in call order.
    pub(crate) fn set_call_seq(&mut self, seq: &std::sync::atomic::AtomicI64) {
        let next = || seq.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        match self {
            Record::Chain(c) => c.call_seq = next(),
            Record::Insert(i) => i.call_seq = next(),
            Record::Event(e) if e.call.is_some() => e.call_seq = next(),
            _ => {}
        }
    }

    pub(crate) fn row_count(&self) -> u64 {
        match self {
            Record::Chain(c) => c.row_count(),
            Record::Insert(i) => i.row_count(),
            Record::Point(_) => 1,
            Record::Event(e) => 1 + u64::from(e.call.is_some()),
            Record::Findings(f) => f.findings.len() as u64 * 2,
        }
    }

    pub(crate) fn is_problem(&self) -> bool {
        match self {
            Record::Chain(c) => c.worst().is_some_and(|s| s >= Severity::Warn),
            Record::Insert(i) => i.refused.is_some(),
            Record::Point(_) => false,
            Record::Event(e) => {
                e.level == rerun::TextLogLevel::WARN
                    || e.level == rerun::TextLogLevel::ERROR
                    || e.level == rerun::TextLogLevel::CRITICAL
            }
            Record::Findings(f) => f.findings.iter().any(Finding::is_problem),
        }
    }
}

pub(crate) fn rows_of(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (Vector3::from(a) - Vector3::from(b)).norm()
}

/// The hop's view of one edge of a chain, with its check values.
struct HopInput<'a> {
    transform: &'a Transform,
    parent: FrameId,
    child: FrameId,
    direction: HopDirection,
    edge_stamp: Stamp,
    factor: Option<f64>,
    parent_from_child: Transform,
    tree: Option<TreeHop>,
}

/// Pushes the probe through `hops` (application order) and through `reference` (same
/// frames), and measures each edge.
fn hop_records(
    hops: &[HopInput<'_>],
    reference: Option<&[Transform]>,
    probe_m: [f64; 3],
    query: Stamp,
) -> Vec<HopRecord> {
    let mut point = probe_m;
    let mut reference_point = reference.map(|_| probe_m);
    let mut partial: Option<Transform> = None;
    hops.iter()
        .enumerate()
        .map(|(k, hop)| {
            let t = hop.transform;
            point = t.apply_point(point);
            if let (Some(r), Some(edge)) = (
                reference_point.as_mut(),
                reference.and_then(|reference| reference.get(k)),
            ) {
                *r = edge.apply_point(*r);
            }
            // The partial transform into_k_from_source, composed in metres (the hops
            // chain by construction, so the fallback is never taken).
            let into_k_from_source = match &partial {
                None => t.clone(),
                Some(below) => t.compose(below).unwrap_or_else(|_| t.clone()),
            };
            let origin = into_k_from_source.apply_point([0.0; 3]);
            let axes = [
                into_k_from_source.apply_vector([1.0, 0.0, 0.0]),
                into_k_from_source.apply_vector([0.0, 1.0, 0.0]),
                into_k_from_source.apply_vector([0.0, 0.0, 1.0]),
            ];
            partial = Some(into_k_from_source);
            let r = t.linear();
            HopRecord {
                into: t.into_frame(),
                from: t.from_frame(),
                parent: hop.parent,
                child: hop.child,
                direction: hop.direction,
                unit: t.unit(),
                authority: t.authority().cloned(),
                is_static: t.is_static(),
                edge_stamp: hop.edge_stamp,
                factor: hop.factor,
                parent_from_child_rows: rows_of(hop.parent_from_child.linear()),
                parent_from_child_m: hop.parent_from_child.translation_m().into(),
                point_m: point,
                reference_m: reference_point,
                residual_m: reference_point.map(|r| distance(point, r)),
                partial_origin_m: origin,
                partial_axes: axes,
                determinant: r.determinant(),
                orthonormality: (r.transpose() * r - Matrix3::identity()).norm(),
                translation_length_m: t.translation_m().norm(),
                age_s: (!t.is_static()).then(|| query.nanos_since(t.stamp()) as f64 * 1e-9),
                tree: hop.tree,
                own_reference: None,
            }
        })
        .collect()
}

/// The reference hop for each hop of a trace: the nominal tree's value of the same edge
/// (same parent and child) at the lookup's time when it has one, else the hop itself. An
/// edge with no nominal value is assumed right, so the residual jumps only where an edge
/// departs from its nominal value.
/// A reference hop, and the nominal edge's exact value and unit when the nominal holds it.
type ReferenceHop = (Transform, Option<(Pose, LengthUnit)>);

/// Each reference hop comes with the nominal edge's exact value and unit (for the
/// evidence), when the nominal tree holds the edge.
fn reference_hops(
    trace: &LookupTrace,
    applied: &[Transform],
    nominal: Option<&FrameTree>,
) -> Option<Vec<ReferenceHop>> {
    let nominal = nominal?;
    Some(
        trace
            .hops
            .iter()
            .zip(applied)
            .map(|(hop, own)| {
                let same_edge = nominal.parent_of(hop.child).ok().flatten() == Some(hop.parent);
                // Traced, so the evidence holds the nominal edge's own stored value.
                let nominal_edge = same_edge
                    .then(|| {
                        nominal
                            .lookup_traced(
                                hop.into_frame(),
                                hop.from_frame(),
                                LookupTime::At(trace.stamp),
                            )
                            .ok()
                    })
                    .flatten();
                match nominal_edge {
                    Some(n) => {
                        let exact = n.hops.first().map(|h| (h.parent_from_child, h.unit));
                        (
                            n.transform
                                .with_stamp(own.stamp())
                                .with_static(own.is_static()),
                            exact,
                        )
                    }
                    None => (own.clone(), None),
                }
            })
            .collect(),
    )
}

/// The findings for an audited chain (composition order): every check on every edge, the
/// chain checks at the query time, and each edge against its reference edge, if any.
pub(crate) fn chain_findings(
    chain: &[Transform],
    reference: Option<&[Transform]>,
    query: Option<Stamp>,
    tolerances: &Tolerances,
) -> Vec<Finding> {
    let mut findings = check::audit_chain(chain, query, tolerances).unwrap_or_default();
    if let Some(reference) = reference {
        let expected: Vec<Option<Transform>> = reference.iter().cloned().map(Some).collect();
        findings.extend(check::nominal_chain(chain, &expected, tolerances).unwrap_or_default());
    }
    findings
}

/// Builds the record of a traced tree lookup; stamps are checked against `data_time` (the
/// lookup's own time, or the time of the data a latest lookup was used for).
pub(crate) fn lookup_record(
    trace: &LookupTrace,
    target: FrameId,
    source: FrameId,
    data_time: Stamp,
    options: &super::RecorderOptions,
    check_stamps: bool,
) -> ChainRecord {
    let (nominal, probe_m, tolerances) = (
        options.nominal.as_deref(),
        options.probe_m,
        &options.tolerances,
    );
    let applied: Vec<Transform> = trace.hops.iter().map(|h| h.transform()).collect();
    let reference_exact = reference_hops(trace, &applied, nominal);
    let exact_of = |k: usize| {
        reference_exact
            .as_ref()
            .and_then(|r| r.get(k))
            .and_then(|(_, exact)| *exact)
    };
    let inputs: Vec<HopInput<'_>> = trace
        .hops
        .iter()
        .zip(&applied)
        .enumerate()
        .map(|(k, (hop, transform))| {
            let (edge_stamp, factor) = match hop.samples {
                HopSamples::Static { stamp } | HopSamples::Exact { stamp } => (stamp, None),
                HopSamples::Between { factor, .. } => (hop.stamp, Some(factor)),
            };
            let parent_from_child = match hop.direction {
                HopDirection::Up => transform.clone(),
                HopDirection::Down => transform.rigid_inverse(),
            };
            HopInput {
                transform,
                parent: hop.parent,
                child: hop.child,
                direction: hop.direction,
                edge_stamp,
                factor,
                parent_from_child,
                tree: Some(TreeHop {
                    samples: hop.samples,
                    parent_from_child: hop.parent_from_child,
                    reference: exact_of(k),
                }),
            }
        })
        .collect();
    let reference: Option<Vec<Transform>> =
        reference_exact.map(|r| r.into_iter().map(|(t, _)| t).collect());
    let hops = hop_records(&inputs, reference.as_deref(), probe_m, data_time);
    let composition_order: Vec<Transform> = applied.into_iter().rev().collect();
    let reference_composition_order: Option<Vec<Transform>> =
        reference.map(|r| r.into_iter().rev().collect());
    let findings = if composition_order.is_empty() {
        Vec::new()
    } else {
        chain_findings(
            &composition_order,
            reference_composition_order.as_deref(),
            check_stamps.then_some(data_time),
            tolerances,
        )
    };
    ChainRecord {
        kind: "lookup",
        target,
        source,
        query: data_time,
        hops,
        findings,
        error: None,
        error_is_finding: true,
        waited_ns: None,
        lookup_seq: 0,
        first_step: 0,
        call_seq: 0,
        residual_tolerance_m: tolerances.nominal_m,
        probe_m,
        // The caller says when it asked; `Latest` until it does.
        tree_query: Some(Box::new(TreeQuery {
            at: LookupTime::Latest,
            time_travel: None,
            evaluated_at: Some(trace.stamp),
            checks_stamps: check_stamps,
            answer: trace.transform.quat_xyzw().ok().map(|rotation_xyzw| Pose {
                rotation_xyzw,
                translation_m: trace.transform.translation_m().into(),
            }),
        })),
        category: None,
        own_query: None,
        expected_m: None,
    }
}

/// A chain of the caller's own transforms to record.
pub(crate) struct OwnChain<'a> {
    /// `"chain"`, `"compose"`, `"check"` or `"known_point"`.
    pub(crate) kind: &'static str,
    /// The chain, composed (the caller has checked that it composes).
    pub(crate) composed: &'a Transform,
    /// The chain in composition order.
    pub(crate) chain: &'a [Transform],
    /// A reference chain with the same frames, for the residual per hop.
    pub(crate) reference: Option<&'a [Transform]>,
    /// The time to check the stamps against.
    pub(crate) query: Option<Stamp>,
    /// The point pushed through, in the chain's source frame.
    pub(crate) probe_m: [f64; 3],
}

/// Builds the record of a chain of the caller's own transforms.
pub(crate) fn chain_record(
    own: OwnChain<'_>,
    extra_findings: Vec<Finding>,
    tolerances: &Tolerances,
) -> ChainRecord {
    let OwnChain {
        kind,
        composed,
        chain,
        reference,
        query,
        probe_m,
    } = own;
    let inputs: Vec<HopInput<'_>> = chain
        .iter()
        .rev()
        .map(|t| HopInput {
            transform: t,
            parent: t.into_frame(),
            child: t.from_frame(),
            direction: HopDirection::Up,
            edge_stamp: t.stamp(),
            factor: None,
            parent_from_child: t.clone(),
            tree: None,
        })
        .collect();
    let reference_applied: Option<Vec<Transform>> =
        reference.map(|r| r.iter().rev().cloned().collect());
    let query_stamp =
        query.unwrap_or_else(|| chain.iter().map(Transform::stamp).max().unwrap_or_default());
    let mut hops = hop_records(&inputs, reference_applied.as_deref(), probe_m, query_stamp);
    if let Some(reference_applied) = reference_applied {
        for (hop, reference) in hops.iter_mut().zip(reference_applied) {
            hop.own_reference = Some(reference);
        }
    }
    let mut findings = chain_findings(chain, reference, query, tolerances);
    findings.extend(extra_findings);
    ChainRecord {
        kind,
        target: composed.into_frame(),
        source: composed.from_frame(),
        query: query_stamp,
        hops,
        findings,
        error: None,
        error_is_finding: true,
        waited_ns: None,
        lookup_seq: 0,
        first_step: 0,
        call_seq: 0,
        residual_tolerance_m: tolerances.nominal_m,
        probe_m,
        tree_query: None,
        category: None,
        own_query: query,
        expected_m: None,
    }
}

/// The record of an operation that failed before producing a chain.
pub(crate) fn failure_record(
    kind: &'static str,
    target: FrameId,
    source: FrameId,
    query: Stamp,
    error: String,
) -> ChainRecord {
    ChainRecord {
        kind,
        target,
        source,
        query,
        hops: Vec::new(),
        findings: Vec::new(),
        error: Some(error),
        error_is_finding: true,
        waited_ns: None,
        lookup_seq: 0,
        first_step: 0,
        call_seq: 0,
        residual_tolerance_m: f64::INFINITY,
        probe_m: [0.0; 3],
        tree_query: None,
        category: None,
        own_query: None,
        expected_m: None,
    }
}

/// The record of a check result computed by a check function in user code: the check's
/// own findings, no hops.
pub(crate) fn check_record(
    kind: &'static str,
    subjects: &[Transform],
    findings: Result<&[Finding], String>,
) -> Option<ChainRecord> {
    let (target, source) = match (subjects.first(), subjects.last()) {
        (Some(first), Some(last)) => (first.into_frame(), last.from_frame()),
        // An empty chain: the check's error says so.
        _ => {
            let none = FrameId::new("<empty chain>").ok()?;
            (none, none)
        }
    };
    let query = subjects
        .iter()
        .map(Transform::stamp)
        .max()
        .unwrap_or_default();
    let (findings, error) = match findings {
        Ok(findings) => (findings.to_vec(), None),
        Err(error) => (Vec::new(), Some(error)),
    };
    Some(ChainRecord {
        kind,
        target,
        source,
        query,
        hops: Vec::new(),
        findings,
        error,
        error_is_finding: true,
        waited_ns: None,
        lookup_seq: 0,
        first_step: 0,
        call_seq: 0,
        residual_tolerance_m: f64::INFINITY,
        probe_m: [0.0; 3],
        tree_query: None,
        category: None,
        own_query: None,
        expected_m: None,
    })
}

/// The record of an insert into a tree, from the tree's observer event.
pub(crate) fn insert_record(insert: &crate::observe::InsertEvent<'_>) -> InsertRecord {
    let refused = insert.outcome.err().map(|e| {
        let finding = match e {
            crate::tree::TreeError::NotRigid { finding, .. } => Some((**finding).clone()),
            _ => None,
        };
        (e.to_string(), finding)
    });
    InsertRecord {
        call: insert.form.name(),
        parent: insert.parent,
        child: insert.child,
        unit: insert.unit,
        authority: insert.authority.cloned(),
        is_static: insert.is_static,
        stamp: insert.stamp,
        rotation_xyzw: insert.rotation_xyzw,
        translation_m: insert.translation_m(),
        refused,
        lookup_seq: 0,
        step: 0,
        call_seq: 0,
        category: None,
    }
}
