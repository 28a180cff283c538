//! Findings computed elsewhere, and the grouped finding lines of the text log.

use super::super::model::FindingsRecord;
use super::super::rows::{FindingRow, TimePoint, level};
use super::{Writer, finding_groups};

impl Writer {
    /// The findings still present when the recording ends, each with its count.
    pub(super) fn log_still_present(&mut self) {
        for line in self.groups.still_present() {
            self.push_finding_line(self.last_time, line);
        }
        // A clean recording says so: an empty findings panel reads as "nothing was
        // checked" as much as "nothing was wrong".
        if let Some(lookups) = self.groups.all_clean()
            && !self.problem_events
        {
            self.push_finding_line(
                self.last_time,
                finding_groups::Line {
                    severity: crate::check::Severity::Info,
                    text: format!(
                        "no findings: every check passed on each of the {lookups} lookups"
                    ),
                },
            );
        }
    }

    pub(super) fn push_finding_line(&mut self, time: TimePoint, line: finding_groups::Line) {
        self.batch.finding_lines.times.push(time);
        self.batch.finding_lines.text.push(line.text);
        self.batch.finding_lines.level.push(level(line.severity));
        self.batch.rows += 1;
    }

    pub(super) fn add_findings(&mut self, record: &FindingsRecord) {
        let time = (0, record.lookup_seq, record.step);
        let texts: Vec<String> = record.findings.iter().map(ToString::to_string).collect();
        for (finding, text) in record.findings.iter().zip(&texts) {
            let stamp_ns = finding.stamp.nanos();
            self.note_stamp(stamp_ns);
            self.batch.findings.push(
                (stamp_ns, record.lookup_seq, record.step),
                FindingRow {
                    text: text.clone(),
                    severity: finding.severity,
                    check: finding.check.name(),
                    order: finding.subject.name(),
                    parent: finding.subject.into,
                    child: finding.subject.from,
                    unit: finding.subject.unit.symbol(),
                    stamp_ns,
                    hop: finding.hop,
                    measured: finding.measured,
                    threshold: finding.threshold,
                },
            );
            self.batch.rows += 1;
        }
        let seen: Vec<finding_groups::Seen<'_>> = record
            .findings
            .iter()
            .zip(&texts)
            .map(|(f, text)| finding_groups::Seen::of(f, text))
            .collect();
        let stamp_ns = record.findings.first().map_or(time.0, |f| f.stamp.nanos());
        for line in self.groups.observe(None, record.lookup_seq, &seen, false) {
            self.push_finding_line((stamp_ns, record.lookup_seq, record.step), line);
        }
        self.evidence
            .add_findings(record, (stamp_ns, record.lookup_seq, record.step));
    }
}
