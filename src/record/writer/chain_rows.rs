//! An audited chain's rows: its hops' edges, its findings, its call and lookup rows, its
//! grouped finding lines and its evidence; what the viewer draws of it is
//! [`super::chain_view`]'s.

use super::super::model::ChainRecord;
use super::super::rows::{CallRow, FindingRow, worst_name};
use super::{Writer, chain_view, finding_groups};
use crate::check::Severity;

impl Writer {
    pub(super) fn add_chain(&mut self, chain: &ChainRecord) {
        let stamp_ns = chain.query.nanos();
        self.note_stamp(stamp_ns);
        let last_step = chain.first_step + chain.hops.len().saturating_sub(1) as i64;
        let lookup_time = (stamp_ns, chain.lookup_seq, chain.first_step);
        self.last_time = (stamp_ns, chain.lookup_seq, last_step);
        for (k, hop) in chain.hops.iter().enumerate() {
            let time = (stamp_ns, chain.lookup_seq, chain.first_step + k as i64);
            self.add_edge(
                hop.parent,
                hop.child,
                time,
                &hop.parent_from_child_rows,
                hop.parent_from_child_m,
                false,
            );
        }
        let faulty = chain_view::first_faulty_hop(chain);
        self.view_chain(chain, faulty);
        let texts: Vec<String> = chain.findings.iter().map(ToString::to_string).collect();
        for (finding, text) in chain.findings.iter().zip(&texts) {
            // A finding's hop counts in composition order; steps run in application order.
            let step = finding
                .hop
                .map(|hop| last_step - hop.min(chain.hops.len().saturating_sub(1)) as i64)
                .unwrap_or(last_step);
            self.batch.findings.push(
                (stamp_ns, chain.lookup_seq, step),
                FindingRow {
                    text: text.clone(),
                    severity: finding.severity,
                    check: finding.check.name(),
                    order: finding.subject.name(),
                    parent: finding.subject.into,
                    child: finding.subject.from,
                    unit: finding.subject.unit.symbol(),
                    stamp_ns: finding.stamp.nanos(),
                    hop: finding.hop,
                    measured: finding.measured,
                    threshold: finding.threshold,
                },
            );
            self.batch.rows += 1;
        }
        let mut seen: Vec<finding_groups::Seen<'_>> = chain
            .findings
            .iter()
            .zip(&texts)
            .map(|(f, text)| finding_groups::Seen::of(f, text))
            .collect();
        let b = &mut self.batch;
        b.calls.push(
            lookup_time,
            CallRow {
                seq: chain.call_seq,
                call: chain.kind,
                parent: chain.target.as_str(),
                child: chain.source.as_str(),
                unit: "m",
                outcome: chain.error.clone().unwrap_or_else(|| "ok".to_owned()),
                waited_ns: chain.waited_ns.unwrap_or(-1),
            },
        );
        b.rows += 1;
        let error_text = chain
            .error
            .as_ref()
            .filter(|_| chain.error_is_finding)
            .map(|error| {
                format!(
                    "{} {} <- {} at {} failed: {error}",
                    chain.kind, chain.target, chain.source, chain.query
                )
            });
        if let Some(text) = &error_text {
            b.findings.push(
                lookup_time,
                FindingRow {
                    text: text.clone(),
                    severity: Severity::Error,
                    check: chain.kind,
                    order: format!("{}_from_{}", chain.target, chain.source),
                    parent: chain.target,
                    child: chain.source,
                    unit: "",
                    stamp_ns,
                    hop: None,
                    measured: f64::NAN,
                    threshold: f64::NAN,
                },
            );
            b.rows += 1;
            seen.push(finding_groups::Seen {
                check: chain.kind,
                into: chain.target,
                from: chain.source,
                severity: Severity::Error,
                measured: f64::NAN,
                text,
            });
        }
        let l = &mut b.lookups;
        l.times.push(lookup_time);
        l.kind.push(chain.kind);
        l.target.push(chain.target.as_str());
        l.source.push(chain.source.as_str());
        l.hops.push(chain.hops.len() as i64);
        l.final_residual_m.push(
            chain
                .hops
                .last()
                .and_then(|h| h.residual_m)
                .unwrap_or(f64::NAN),
        );
        l.findings.push(chain.findings.len() as i64);
        l.worst.push(worst_name(chain.worst()));
        l.error.push(chain.error.clone().unwrap_or_default());
        l.faulty_hop.push(faulty.map_or(0, |k| k as i64 + 1));
        l.faulty_edge.push(
            faulty
                .and_then(|k| chain.hops.get(k))
                .map(|h| format!("{}_from_{}", h.parent, h.child))
                .unwrap_or_default(),
        );
        b.rows += 1;
        let scope = Some((chain.target, chain.source));
        let lines = self
            .groups
            .observe(scope, chain.lookup_seq, &seen, !chain.hops.is_empty());
        for line in lines {
            self.push_finding_line(self.last_time, line);
        }
        self.evidence.add_chain(chain, lookup_time);
    }
}
