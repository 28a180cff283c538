//! An insert's rows: its call row, and its edge and metadata, or its refusal as a
//! finding.

use super::super::model::InsertRecord;
use super::super::rows::{CallRow, FindingRow};
use super::edges::EdgeMeta;
use super::{Writer, finding_groups};
use crate::check::Severity;

impl Writer {
    pub(super) fn add_insert(&mut self, insert: &InsertRecord) {
        let stamp_ns = insert.stamp.nanos();
        self.note_stamp(stamp_ns);
        let time = (stamp_ns, insert.lookup_seq, insert.step);
        self.last_time = time;
        self.batch.calls.push(
            time,
            CallRow {
                seq: insert.call_seq,
                call: insert.call,
                parent: insert.parent.as_str(),
                child: insert.child.as_str(),
                unit: insert.unit.symbol(),
                outcome: insert
                    .refused
                    .as_ref()
                    .map_or_else(|| "ok".to_owned(), |(why, _)| why.clone()),
                waited_ns: -1,
            },
        );
        self.batch.rows += 1;
        let Some((why, finding)) = &insert.refused else {
            let [x, y, z, w] = insert.rotation_xyzw;
            let q = nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, x, y, z));
            let m = q.to_rotation_matrix();
            let rows = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
            self.add_edge(
                insert.parent,
                insert.child,
                time,
                &rows,
                insert.translation_m,
                true,
            );
            if insert.is_static {
                self.note_same_place(insert.parent, insert.child, insert.translation_m);
            }
            // The metadata once per edge, and again when it changes (a re-parenting, a new
            // authority): not with every sample.
            let meta: EdgeMeta = (
                insert.parent,
                insert.unit.symbol(),
                insert.authority.as_deref().unwrap_or("").to_owned(),
                if insert.is_static {
                    "static"
                } else {
                    "dynamic"
                },
            );
            if self.edge_meta.get(&insert.child) != Some(&meta) {
                let edge = self.batch.edges.entry(insert.child).or_default();
                edge.inserts.push(time);
                edge.insert_parent.push(insert.parent.as_str());
                edge.unit.push(meta.1);
                edge.authority.push(meta.2.clone());
                edge.kind.push(meta.3);
                edge.edge_stamp_ns.push(stamp_ns);
                self.edge_meta.insert(insert.child, meta);
                self.batch.rows += 1;
            }
            return;
        };
        let text = format!(
            "refused {} {} -> {} [{}] at {}: {why}",
            insert.call, insert.parent, insert.child, insert.unit, insert.stamp
        );
        let severity = finding.as_ref().map_or(Severity::Error, |f| f.severity);
        let check = finding.as_ref().map_or("insert", |f| f.check.name());
        let measured = finding.as_ref().map_or(f64::NAN, |f| f.measured);
        let seen = [finding_groups::Seen {
            check,
            into: insert.parent,
            from: insert.child,
            severity,
            measured,
            text: &text,
        }];
        let lines = self.groups.observe(None, insert.lookup_seq, &seen, false);
        for line in lines {
            self.push_finding_line(time, line);
        }
        self.evidence.add_refused_insert(insert, time);
        self.batch.findings.push(
            time,
            FindingRow {
                text,
                severity,
                check,
                order: format!("{}_from_{}", insert.parent, insert.child),
                parent: insert.parent,
                child: insert.child,
                unit: insert.unit.symbol(),
                stamp_ns,
                hop: None,
                measured,
                threshold: finding.as_ref().map_or(f64::NAN, |f| f.threshold),
            },
        );
        self.batch.rows += 1;
    }
}
