//! When, and where, a 3D view rendering in one root frame can place each frame of a tree
//! whose edges arrive over time.
//!
//! The viewer resolves every entity of a 3D view at the time cursor: one whose
//! `CoordinateFrame` is not logged yet falls back to the frame its entity path implies
//! (`tf#/frames/map`), and one whose frame has no path to the view's frame (yet) puts a
//! red error badge on the view ("No transform path from ... to the view's target frame").
//! So a frame's entities must be in a frame the view can place at every instant: their
//! own from the first instant their frame has a path to the root, and one that draws
//! nothing before it.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

/// Holds at every time: a static edge, or a frame reached through static edges only.
pub(crate) const ALWAYS_NS: i64 = i64::MIN;

/// One edge of the tree as the view uses it.
#[derive(Debug, Clone)]
pub(crate) struct PlacedEdge {
    pub(crate) parent: String,
    pub(crate) child: String,
    /// From when the edge holds, per timeline (one time per timeline the view may be
    /// scrubbed on, in the caller's order); [`ALWAYS_NS`] for a static edge.
    pub(crate) since_ns: [i64; 2],
    /// `parent_from_child`'s translation, metres (the first sample's, or a static
    /// edge's latest): where the eye looks.
    pub(crate) translation_m: [f64; 3],
    /// Its rotation, `x, y, z, w`; normalised here.
    pub(crate) rotation_xyzw: [f64; 4],
}

/// For each frame with a path to `root` (edges taken either way, as tf2 and the viewer
/// take them), the first time on each timeline at which that path holds: the earliest,
/// over all paths, of the latest `since` along the path. Frames without a path are
/// absent; `root` holds at [`ALWAYS_NS`].
pub(crate) fn placeable_since_ns(edges: &[PlacedEdge], root: &str) -> HashMap<String, [i64; 2]> {
    let mut since: HashMap<String, [i64; 2]> = HashMap::new();
    for timeline in 0..2 {
        // Dijkstra on the bottleneck (max) of the path instead of its sum.
        let mut best: HashMap<&str, i64> = HashMap::from([(root, ALWAYS_NS)]);
        let mut queue = BinaryHeap::from([Reverse((ALWAYS_NS, root))]);
        while let Some(Reverse((time_ns, frame))) = queue.pop() {
            if best.get(frame).is_some_and(|b| *b < time_ns) {
                continue;
            }
            for edge in edges {
                let other = if edge.parent == frame {
                    edge.child.as_str()
                } else if edge.child == frame {
                    edge.parent.as_str()
                } else {
                    continue;
                };
                let through_ns = time_ns.max(edge.since_ns[timeline]);
                if best.get(other).is_none_or(|b| through_ns < *b) {
                    best.insert(other, through_ns);
                    queue.push(Reverse((through_ns, other)));
                }
            }
        }
        for (frame, time_ns) in best {
            since.entry(frame.to_owned()).or_insert([ALWAYS_NS; 2])[timeline] = time_ns;
        }
    }
    since
}

/// The origin of each frame with a path to `root`, in `root`'s frame, metres, with the
/// edges' poses; frames in the order first reached.
pub(crate) fn frame_origins_m(edges: &[PlacedEdge], root: &str) -> Vec<(String, [f64; 3])> {
    let pose = |e: &PlacedEdge| -> Option<Isometry3<f64>> {
        let [x, y, z, w] = e.rotation_xyzw;
        let q = Quaternion::new(w, x, y, z);
        let norm = q.norm();
        if !norm.is_finite() || norm == 0.0 || e.translation_m.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let [tx, ty, tz] = e.translation_m;
        Some(Isometry3::from_parts(
            Translation3::new(tx, ty, tz),
            UnitQuaternion::new_normalize(q),
        ))
    };
    let mut placed: Vec<(String, Isometry3<f64>)> = vec![(root.to_owned(), Isometry3::identity())];
    let mut next = 0;
    while let Some((frame, root_from_frame)) = placed.get(next).cloned() {
        next += 1;
        for edge in edges {
            let (other, root_from_other) = if edge.parent == frame {
                let Some(parent_from_child) = pose(edge) else {
                    continue;
                };
                (&edge.child, root_from_frame * parent_from_child)
            } else if edge.child == frame {
                let Some(parent_from_child) = pose(edge) else {
                    continue;
                };
                (&edge.parent, root_from_frame * parent_from_child.inverse())
            } else {
                continue;
            };
            if !placed.iter().any(|(f, _)| f == other) {
                placed.push((other.clone(), root_from_other));
            }
        }
    }
    placed
        .into_iter()
        .map(|(frame, root_from_frame)| {
            let t = root_from_frame.translation.vector;
            (frame, [t.x, t.y, t.z])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(parent: &str, child: &str, since_ns: [i64; 2], x_m: f64) -> PlacedEdge {
        PlacedEdge {
            parent: parent.to_owned(),
            child: child.to_owned(),
            since_ns,
            translation_m: [x_m, 0.0, 0.0],
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        }
    }

    #[test]
    fn a_frame_is_placeable_once_every_edge_of_its_earliest_path_holds() {
        // The sensor bags' robot: statics under base_link, odom -> base_link from 0 ms,
        // map -> odom from 7 ms (stamps 2 ms earlier); a second way to map from 5 ms.
        let edges = [
            edge("base_link", "laser", [ALWAYS_NS; 2], 0.2),
            edge("odom", "base_link", [0, -2], 1.0),
            edge("map", "odom", [7, 5], 3.0),
            edge("map", "beacon", [5, 3], 1.0),
            edge("beacon", "base_link", [9, 1], 1.0),
            edge("arm_base", "tool0", [ALWAYS_NS; 2], 0.1),
        ];
        let since = placeable_since_ns(&edges, "base_link");
        assert_eq!(since["base_link"], [ALWAYS_NS; 2]);
        assert_eq!(since["laser"], [ALWAYS_NS; 2]);
        assert_eq!(since["odom"], [0, -2]);
        // Through odom on the log timeline (7 < 9), through beacon on the stamps (3 < 5).
        assert_eq!(since["map"], [7, 3]);
        // On the log time beacon is reached through map (7) before its own edge holds (9).
        assert_eq!(since["beacon"], [7, 1]);
        assert!(!since.contains_key("tool0"), "another tree has no path");
    }

    #[test]
    fn origins_compose_edges_either_way() {
        let mut turned = edge("odom", "base_link", [0, 0], 1.0);
        // A quarter turn about z: base_link's x is odom's y.
        let half = std::f64::consts::FRAC_PI_4;
        turned.rotation_xyzw = [0.0, 0.0, half.sin(), half.cos()];
        let edges = [
            turned,
            edge("base_link", "laser", [ALWAYS_NS; 2], 0.5),
            edge("map", "odom", [0, 0], 3.0),
        ];
        let origins: HashMap<String, [f64; 3]> =
            frame_origins_m(&edges, "laser").into_iter().collect();
        let near = |a: [f64; 3], b: [f64; 3]| (0..3).all(|i| (a[i] - b[i]).abs() < 1e-9);
        assert!(near(origins["laser"], [0.0, 0.0, 0.0]));
        assert!(near(origins["base_link"], [-0.5, 0.0, 0.0]));
        // odom's origin seen from base_link: -R^T t = (0, 1, 0), then -0.5 in x.
        assert!(
            near(origins["odom"], [-0.5, 1.0, 0.0]),
            "{:?}",
            origins["odom"]
        );
        // map is 3 m behind odom along odom's x, which is base_link's -y.
        assert!(
            near(origins["map"], [-0.5, 4.0, 0.0]),
            "{:?}",
            origins["map"]
        );
    }
}
