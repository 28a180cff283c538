//! A tree edge's `Transform3D` rows: written when its value moves by more than the
//! drawing resolution, or, for an insert, always.

use super::super::rows::TimePoint;
use super::{Writer, f32s};
use crate::frame::FrameId;

/// Column-major f32, as Rerun's `Mat3x3` stores it.
fn column_major(rows: &[[f64; 3]; 3]) -> [f32; 9] {
    std::array::from_fn(|i| rows[i % 3][i / 3] as f32)
}

/// The last value written on an edge's entity, so a hop that repeats it writes nothing.
pub(super) type EdgeValue = (FrameId, [f32; 3], [f32; 9]);
/// Whether an edge's value moved by more than the drawing resolution: 1 cm, or about
/// 0.3 degrees in any matrix element, or to another parent.
fn edge_moved(a: &EdgeValue, b: &EdgeValue) -> bool {
    let far = |x: &[f32], y: &[f32], limit: f32| {
        x.iter().zip(y).any(|(p, q)| {
            let d = (p - q).abs();
            d.is_nan() || d > limit
        })
    };
    a.0 != b.0 || far(&a.1, &b.1, 0.01) || far(&a.2, &b.2, 0.005)
}

/// An edge's metadata as last written: parent, unit, authority, kind.
pub(super) type EdgeMeta = (FrameId, &'static str, String, &'static str);

impl Writer {
    /// A `Transform3D` row of the edge `parent -> child`; a hop that repeats the value last
    /// written writes nothing (unless `always`, for an insert: the data itself).
    pub(super) fn add_edge(
        &mut self,
        parent: FrameId,
        child: FrameId,
        time: TimePoint,
        rows: &[[f64; 3]; 3],
        t_m: [f64; 3],
        always: bool,
    ) {
        self.note_world(parent);
        self.note_frame(parent);
        self.note_frame(child);
        let value: EdgeValue = (parent, f32s(t_m), column_major(rows));
        // A hop that repeats an edge's value, or moves it less than the drawing resolution
        // (an interpolated hop between samples already drawn), adds nothing to the view;
        // the exact value is in the evidence rows.
        if !always
            && self
                .edge_values
                .get(&child)
                .is_some_and(|last| !edge_moved(last, &value))
        {
            return;
        }
        let edge = self.batch.edges.entry(child).or_default();
        edge.times.push(time);
        edge.parent.push(parent.as_str());
        edge.child.push(child.as_str());
        edge.translation.push(value.1);
        edge.columns_major.push(value.2);
        self.edge_values.insert(child, value);
        self.batch.rows += 1;
    }
}
