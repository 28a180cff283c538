//! A recording summed up for a person: findings grouped by check and edge (one line per
//! group, however often it repeats), and for each failing lookup the hop where it goes
//! wrong.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{
    DiagnosisRow, DiffRow, EdgeRow, FindingRow, HopRow, LoggedFinding, LookupRow, ProgramLine,
    Recording, RecordingKind, Truncation,
};

/// A residual above this many metres counts as the chain diverging from its reference.
/// The nominal check's default tolerance: the recording does not hold the run's own
/// tolerances until the evidence rows are read.
pub const RESIDUAL_TOLERANCE_M: f64 = 1e-3;

/// A point on the recording's timelines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct TimeRef {
    /// The lookup's number ([`crate::evidence::lookup_number`]).
    pub lookup: i64,
    /// The `stamp` timeline, ns.
    pub stamp_ns: i64,
}

/// Every finding of one check on one edge.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FindingGroup {
    /// The check's name.
    pub check: String,
    /// The worst severity in the group.
    pub severity: String,
    /// The edge, as `into_from_from`.
    pub order: String,
    /// The subject's into-frame.
    pub parent: String,
    /// The subject's from-frame.
    pub child: String,
    /// Finding rows in the group.
    pub count: usize,
    /// Distinct lookups among them.
    pub lookups: usize,
    /// The first occurrence.
    pub first: TimeRef,
    /// The last occurrence.
    pub last: TimeRef,
    /// The first occurrence in words.
    pub message: String,
}

/// How the faulty hop was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum FaultBasis {
    /// The recorder's own verdict, written with the lookup (`lookups.faulty_hop`), made
    /// with the run's tolerances.
    Recorded,
    /// The first hop whose residual against the reference exceeds the tolerance.
    Residual,
    /// No residual (no reference): the first hop, from the source end, a warning or error
    /// finding names.
    Finding,
}

/// The first hop of a failing lookup where it goes wrong.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultyHop {
    /// The hop's number in application order, from 1 at the source end.
    pub hop: i64,
    /// The edge's parent frame.
    pub parent: String,
    /// The edge's child frame.
    pub child: String,
    /// `into_from_from` as applied.
    pub order: String,
    /// The edge's unit.
    pub unit: Option<String>,
    /// The residual after this hop, metres.
    pub residual_m: Option<f64>,
    /// The residual before it, metres (0 before the first hop).
    pub residual_before_m: Option<f64>,
    /// How this hop was picked.
    pub basis: FaultBasis,
    /// The warning and error checks that name this hop.
    pub checks: Vec<String>,
}

/// A lookup with a warning or an error, and where it goes wrong.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailingLookup {
    /// The lookup's number ([`crate::evidence::lookup_number`]).
    pub lookup: i64,
    /// Its query time, ns.
    pub query_ns: i64,
    /// The target frame.
    pub target: String,
    /// The source frame.
    pub source: String,
    /// The worst severity.
    pub worst: String,
    /// The error, for a failed lookup.
    pub error: Option<String>,
    /// Its warning and error checks, sorted, once each.
    pub checks: Vec<String>,
    /// The first faulty hop, when one can be told.
    pub faulty_hop: Option<FaultyHop>,
}

/// What `frame-audit inspect` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// What wrote the recording: `recorder`, `bag_audit`, `diagnosis` or `diff`.
    pub kind: RecordingKind,
    /// The file's length, bytes.
    pub total_bytes: u64,
    /// `None` when whole; else how far it was read (the rest of the report covers that).
    pub truncation: Option<Truncation>,
    /// Messages skipped as undecodable.
    pub skipped_messages: usize,
    /// The recording's application id.
    pub application_id: Option<String>,
    /// Every frame, sorted.
    pub frames: Vec<String>,
    /// Every edge.
    pub edges: Vec<EdgeRow>,
    /// Audited lookups.
    pub lookups: usize,
    /// Observed tree calls.
    pub calls: usize,
    /// Finding rows in all.
    pub finding_rows: usize,
    /// Findings grouped by check and edge, worst first.
    pub findings: Vec<FindingGroup>,
    /// Lookups with a warning or an error, in order.
    pub failing_lookups: Vec<FailingLookup>,
    /// Evidence rows held.
    pub evidence_rows: usize,
    /// A bag audit's findings, one per check and edge as the audit grouped them, most
    /// severe first (empty for other recordings).
    pub bag_findings: Vec<LoggedFinding>,
    /// The program's own lines (`findings/program`): what a command found in its input
    /// file, or what a program logged itself.
    pub program_lines: Vec<ProgramLine>,
    /// A diagnosis recording's diagnosis: the findings line naming the edge and the
    /// mistake, and the ranked hypotheses.
    pub diagnosis: Option<DiagnosisRow>,
    /// A diff's recording's sides and difference lines (`diff --rrd`).
    pub diff: Option<DiffRow>,
}

impl Report {
    /// `true` when some finding is a warning or an error.
    pub fn has_problems(&self) -> bool {
        self.findings
            .iter()
            .any(|g| super::findings::is_problem_severity(&g.severity))
            || !self.failing_lookups.is_empty()
            || self.bag_findings.iter().any(LoggedFinding::is_problem)
            || self.program_lines.iter().any(ProgramLine::is_problem)
            || self
                .diagnosis
                .as_ref()
                .is_some_and(DiagnosisRow::is_problem)
            || self.diff.as_ref().is_some_and(DiffRow::is_problem)
    }
}

fn severity_rank(severity: &str) -> u8 {
    match severity {
        "error" => 3,
        "warn" => 2,
        "info" => 1,
        _ => 0,
    }
}

/// The findings grouped by (check, into-frame, from-frame), worst severity first, then by
/// first appearance.
pub fn group_findings(findings: &[FindingRow]) -> Vec<FindingGroup> {
    let mut groups: BTreeMap<(String, String, String), (FindingGroup, Vec<i64>)> = BTreeMap::new();
    for f in findings {
        let time = TimeRef {
            lookup: f.lookup,
            stamp_ns: f.stamp_ns,
        };
        let key = (f.check.clone(), f.parent.clone(), f.child.clone());
        let (group, lookups) = groups.entry(key).or_insert_with(|| {
            (
                FindingGroup {
                    check: f.check.clone(),
                    severity: f.severity.clone(),
                    order: f.order.clone(),
                    parent: f.parent.clone(),
                    child: f.child.clone(),
                    count: 0,
                    lookups: 0,
                    first: time,
                    last: time,
                    message: f.message.clone(),
                },
                Vec::new(),
            )
        });
        group.count += 1;
        if severity_rank(&f.severity) > severity_rank(&group.severity) {
            group.severity = f.severity.clone();
        }
        if (time.lookup, time.stamp_ns) < (group.first.lookup, group.first.stamp_ns) {
            group.first = time;
            group.message = f.message.clone();
        }
        if (time.lookup, time.stamp_ns) >= (group.last.lookup, group.last.stamp_ns) {
            group.last = time;
        }
        if !f.is_refusal() {
            lookups.push(f.lookup);
        }
    }
    let mut out: Vec<FindingGroup> = groups
        .into_values()
        .map(|(mut group, mut lookups)| {
            lookups.sort_unstable();
            lookups.dedup();
            group.lookups = lookups.len();
            group
        })
        .collect();
    out.sort_by(|a, b| {
        severity_rank(&b.severity)
            .cmp(&severity_rank(&a.severity))
            .then(a.first.lookup.cmp(&b.first.lookup))
            .then(a.check.cmp(&b.check))
    });
    out
}

/// The first hop of `lookup` where the chain goes wrong: by residual when the recording
/// has one, else by the warning and error findings that name a hop.
pub fn faulty_hop(
    lookup: &LookupRow,
    hops: &[HopRow],
    findings: &[&FindingRow],
) -> Option<FaultyHop> {
    let checks_at = |hop: i64| -> Vec<String> {
        let mut checks: Vec<String> = findings
            .iter()
            .filter(|f| f.is_problem())
            .filter(|f| f.hop.map(|c| application_hop(lookup, c)) == Some(hop))
            .map(|f| f.check.clone())
            .collect();
        checks.sort();
        checks.dedup();
        checks
    };
    let make = |index: usize, basis| {
        let hop: &HopRow = hops.get(index)?;
        let before = if index == 0 {
            Some(0.0)
        } else {
            hops.get(index - 1).and_then(|h| h.residual_m)
        };
        Some(FaultyHop {
            hop: hop.hop,
            parent: hop.parent.clone(),
            child: hop.child.clone(),
            order: hop.order.clone(),
            unit: hop.unit.clone(),
            residual_m: hop.residual_m,
            residual_before_m: before,
            basis,
            checks: checks_at(hop.hop),
        })
    };
    if let Some(index) = lookup
        .recorded_faulty_hop
        .and_then(|k| hops.iter().position(|h| h.hop == k))
    {
        return make(index, FaultBasis::Recorded);
    }
    if let Some(index) = hops
        .iter()
        .position(|h| h.residual_m.is_some_and(|r| r > RESIDUAL_TOLERANCE_M))
    {
        return make(index, FaultBasis::Residual);
    }
    let first_named = findings
        .iter()
        .filter(|f| f.is_problem())
        .filter_map(|f| f.hop)
        .map(|c| application_hop(lookup, c))
        .min()?;
    let index = hops.iter().position(|h| h.hop == first_named)?;
    make(index, FaultBasis::Finding)
}

/// A finding's hop counts in composition order (0 at the target end); the hop table in
/// application order (1 at the source end).
fn application_hop(lookup: &LookupRow, composition_index: i64) -> i64 {
    // Both numbers come from the file: a damaged one must not overflow.
    lookup.hops.saturating_sub(composition_index)
}

impl Recording {
    /// The summary `frame-audit inspect` prints.
    pub fn report(&self) -> Report {
        let mut hops_of: BTreeMap<i64, Vec<HopRow>> = BTreeMap::new();
        for hop in &self.hops {
            hops_of.entry(hop.lookup).or_default().push(hop.clone());
        }
        let mut findings_of: BTreeMap<i64, Vec<&FindingRow>> = BTreeMap::new();
        for finding in self.findings.iter().filter(|f| !f.is_refusal()) {
            findings_of.entry(finding.lookup).or_default().push(finding);
        }
        let failing_lookups = self
            .lookups
            .iter()
            .filter(|l| super::findings::is_problem_severity(&l.worst) || l.error.is_some())
            .map(|l| {
                let findings = findings_of.get(&l.lookup).cloned().unwrap_or_default();
                let hops = hops_of.get(&l.lookup).cloned().unwrap_or_default();
                let mut checks: Vec<String> = findings
                    .iter()
                    .filter(|f| f.is_problem())
                    .map(|f| f.check.clone())
                    .collect();
                checks.sort();
                checks.dedup();
                FailingLookup {
                    lookup: l.lookup,
                    query_ns: l.query_ns,
                    target: l.target.clone(),
                    source: l.source.clone(),
                    worst: l.worst.clone(),
                    error: l.error.clone(),
                    checks,
                    faulty_hop: faulty_hop(l, &hops, &findings),
                }
            })
            .collect();
        let mut bag_findings = self.bag_findings.clone();
        bag_findings.sort_by_key(|f| std::cmp::Reverse(severity_rank(&f.severity)));
        Report {
            kind: self.kind,
            total_bytes: self.total_bytes,
            truncation: self.truncation.clone(),
            skipped_messages: self.skipped_messages,
            application_id: self.application_id.clone(),
            frames: self.frames.clone(),
            edges: self.edges.clone(),
            lookups: self.lookups.len(),
            calls: self.calls,
            finding_rows: self.findings.len(),
            findings: group_findings(&self.findings),
            failing_lookups,
            evidence_rows: self.evidence.len(),
            bag_findings,
            program_lines: self.program_lines.clone(),
            diagnosis: self.diagnosis.clone(),
            diff: self.diff.clone(),
        }
    }
}
