//! A tree file into a [`FrameTree`], and a tree back into a tree file, losing nothing:
//! every edge, unit, authority, and every buffered sample bit for bit.

use super::error::SpecError;
use super::format::{EdgeEntry, PoseEntry, Rotation, SampleEntry, StampForm, TreeFile};
use crate::frame::LengthUnit;
use crate::tree::{EdgeSample, EdgeSpec, FrameTree, TreeConfig, TreeError};

/// The tree the file describes. The cache window is widened to hold every sample of the
/// file (at least tf2's 10 s).
///
/// # Errors
///
/// [`SpecError::Edge`] for an edge the tree refuses (a non-rigid matrix, a conflict),
/// [`SpecError::Sample`] for a refused sample (a repeated stamp, a quaternion far from
/// unit length). The first refusal is returned; [`to_tree_lenient`] returns them all.
///
/// # Examples
///
/// ```
/// use frame_audit::spec::{self, FileFormat, SpecError};
/// use frame_audit::tree::LookupTime;
/// let text = "schema_version: 1\nedges:\n  - {parent: base_link, child: laser, static: true, rpy: [0, 0, 0], translation: [0.2, 0, 0]}\n";
/// let tree = spec::to_tree(&spec::read_str("robot.yaml", text, FileFormat::Yaml)?, "robot.yaml")?;
/// assert_eq!(tree.lookup("base_link", "laser", LookupTime::Latest)?.apply_point([0.0; 3]), [0.2, 0.0, 0.0]);
/// // A mirror reads as a file (the checks must see it) but no tree edge can hold it.
/// let mirror = "schema_version: 1\nedges:\n  - {parent: a, child: b, static: true,\n     matrix: [[1, 0, 0], [0, -1, 0], [0, 0, 1]], translation: [0, 0, 0]}\n";
/// let file = spec::read_str("mirror.yaml", mirror, FileFormat::Yaml)?;
/// assert!(matches!(spec::to_tree(&file, "mirror.yaml"), Err(SpecError::Edge { .. })));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn to_tree(file: &TreeFile, name: &str) -> Result<FrameTree, SpecError> {
    let (tree, mut refused) = to_tree_lenient(file, name);
    if refused.is_empty() {
        Ok(tree)
    } else {
        Err(refused.swap_remove(0))
    }
}

/// [`to_tree`] that keeps going: every edge and sample the tree accepts is in it, and
/// each refusal is returned (an edge refused whole stops at its first error).
pub fn to_tree_lenient(file: &TreeFile, name: &str) -> (FrameTree, Vec<SpecError>) {
    let tree = FrameTree::with_config(config_for(file));
    let mut refused = Vec::new();
    for (index, edge) in file.edges.iter().enumerate() {
        if let Err(e) = insert_edge(&tree, edge, index, name) {
            refused.push(e);
        }
    }
    (tree, refused)
}

/// A window that holds every sample of the file.
pub fn config_for(file: &TreeFile) -> TreeConfig {
    let default = TreeConfig::default();
    let widest_ns = file
        .edges
        .iter()
        .filter_map(EdgeEntry::stamp_range)
        .map(|(oldest, newest)| newest.nanos_since(oldest))
        .max()
        .unwrap_or(0);
    TreeConfig {
        cache_window_ns: default.cache_window_ns.max(widest_ns.saturating_add(1)),
        ..default
    }
}

fn insert_edge(
    tree: &FrameTree,
    edge: &EdgeEntry,
    index: usize,
    name: &str,
) -> Result<(), SpecError> {
    let edge_error = |message: String| SpecError::Edge {
        file: name.to_owned(),
        position: None,
        index,
        parent: edge.parent.clone(),
        child: edge.child.clone(),
        message,
    };
    let handle = tree
        .edge_handle(
            edge.parent.as_str(),
            edge.child.as_str(),
            EdgeSpec {
                unit: edge.unit,
                authority: edge.authority.as_deref().map(Into::into),
                is_static: edge.is_static,
            },
        )
        .map_err(|e| edge_error(e.to_string()))?;
    for (i, sample) in edge.samples.iter().enumerate() {
        let sample_error = |source: TreeError| SpecError::Sample {
            file: name.to_owned(),
            index,
            sample: i,
            source: Box::new(source),
        };
        let rotation_xyzw = match sample.pose.rotation {
            // The quaternion forms go to the tree as written, so the tree's own norm check
            // (tf2's tolerance) judges them and a round trip stays exact.
            Rotation::QuatXyzw(q) => q,
            Rotation::QuatWxyz([w, x, y, z]) => [x, y, z, w],
            _ => edge
                .transform(sample)
                .and_then(|t| t.quat_xyzw())
                .map_err(|e| edge_error(format!("sample {i}: {e}")))?,
        };
        tree.insert(
            &handle,
            &EdgeSample {
                stamp: sample.stamp,
                rotation_xyzw,
                translation: sample.pose.translation,
            },
        )
        .map_err(sample_error)?;
    }
    Ok(())
}

/// The translation in `unit` that the tree turns back into exactly `meters`.
///
/// The tree stores metres; every stored value came from some value in the edge's unit,
/// so such a value exists, within a few ulps of `meters / factor`.
fn exact_in_unit(meters: f64, unit: LengthUnit) -> f64 {
    let first = unit.from_meters(meters);
    if unit == LengthUnit::Meter || unit.to_meters(first) == meters {
        return first;
    }
    let (mut below, mut above) = (first, first);
    for _ in 0..16 {
        below = below.next_down();
        above = above.next_up();
        for candidate in [below, above] {
            if unit.to_meters(candidate) == meters {
                return candidate;
            }
        }
    }
    first
}

/// The tree as a tree file: each edge with its unit, authority and every buffered
/// sample (rotation as `quat_xyzw`, translation in the edge's unit), so that
/// [`to_tree`] rebuilds exactly the same tree.
pub fn from_tree(tree: &FrameTree) -> TreeFile {
    let edges = tree
        .export_edges()
        .into_iter()
        // An edge declared through a handle that never got a sample has nothing to write.
        .filter(|edge| !edge.samples.is_empty())
        .map(|edge| EdgeEntry {
            parent: edge.parent.as_str().to_owned(),
            child: edge.child.as_str().to_owned(),
            is_static: edge.is_static,
            unit: edge.unit,
            authority: edge.authority.as_deref().map(str::to_owned),
            samples: edge
                .samples
                .iter()
                .map(|(stamp, pose)| SampleEntry {
                    stamp: *stamp,
                    stamp_given_in: StampForm::Nanoseconds,
                    pose: PoseEntry::quat_xyzw(
                        pose.rotation_xyzw,
                        pose.translation_m.map(|m| exact_in_unit(m, edge.unit)),
                    ),
                })
                .collect(),
            composed_from: None,
            uncertainty: None,
        })
        .collect();
    TreeFile {
        frames: Vec::new(),
        edges,
    }
}
