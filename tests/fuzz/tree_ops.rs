//! Drives a `FrameTree` with arbitrary sequences of operations (inserts by name and by
//! handle, batches, reparents, every form of lookup, summaries) from an arbitrary
//! configuration, and checks after each one what must always hold:
//! - nothing panics, whatever the names, numbers, stamps or configuration;
//! - a refused operation leaves the tree exactly as it was (frames, edges, samples,
//!   outputs), and a read-only one changes nothing;
//! - no `Ok` answer holds a non-finite number;
//! - a tree whose configuration is invalid refuses every insert with `InvalidConfig`;
//! - the text tree has one line per frame, and the YAML and DOT summaries name every edge.

use std::time::Duration;

use arbitrary::{Result, Unstructured};
use frame_audit::tree::{EdgeSample, EdgeSpec, FrameTree, LookupTime, TreeConfig, TreeError};
use frame_audit::{FrameId, LengthUnit, Stamp, Transform};

const POOL: [&str; 8] = ["map", "odom", "base_link", "camera", "a", "b", "/a", "c"];

/// A frame name: usually from a small pool (so edges meet), sometimes anything.
fn name(u: &mut Unstructured<'_>) -> Result<String> {
    if u.ratio(1, 6)? {
        let raw: String = u.arbitrary()?;
        Ok(raw.chars().take(40).collect())
    } else {
        Ok(POOL[u.choose_index(POOL.len())?].to_owned())
    }
}

/// A stamp near a few interesting places: small, the ends of i64, or anything.
fn stamp(u: &mut Unstructured<'_>) -> Result<Stamp> {
    Ok(Stamp::from_nanos(match u.int_in_range(0..=5)? {
        0 => i64::MIN,
        1 => i64::MAX,
        2 => u.arbitrary()?,
        _ => u.int_in_range(-20..=20)?,
    }))
}

/// A float that is usually ordinary, sometimes huge, tiny or not finite.
fn number(u: &mut Unstructured<'_>) -> Result<f64> {
    Ok(match u.int_in_range(0..=7)? {
        0 => u.arbitrary()?,
        1 => f64::NAN,
        2 => 1e300,
        3 => 1e15,
        _ => f64::from(u.int_in_range(-4i8..=4)?) * 0.5,
    })
}

fn quaternion(u: &mut Unstructured<'_>) -> Result<[f64; 4]> {
    if u.ratio(3, 4)? {
        return Ok([0.0, 0.0, 0.0, 1.0]);
    }
    Ok([number(u)?, number(u)?, number(u)?, number(u)?])
}

fn lookup_time(u: &mut Unstructured<'_>) -> Result<LookupTime> {
    Ok(if u.ratio(1, 3)? {
        LookupTime::Latest
    } else {
        LookupTime::At(stamp(u)?)
    })
}

fn unit(u: &mut Unstructured<'_>) -> Result<LengthUnit> {
    Ok(LengthUnit::ALL[u.choose_index(LengthUnit::ALL.len())?])
}

fn transform(u: &mut Unstructured<'_>, is_static: bool) -> Result<Option<Transform>> {
    let (parent, child) = (name(u)?, name(u)?);
    let mut builder = Transform::builder(parent.as_str(), child.as_str())
        .quat_xyzw(quaternion(u)?)
        .translation([number(u)?, number(u)?, number(u)?], unit(u)?)
        .stamp(stamp(u)?);
    if is_static {
        builder = builder.static_edge();
    }
    if u.ratio(1, 4)? {
        builder = builder.authority(name(u)?);
    }
    Ok(builder.build().ok())
}

/// One edge as the snapshot sees it: child, parent, static, buffered samples, newest and
/// oldest stamps, samples inserted.
type EdgeRow = (
    FrameId,
    FrameId,
    bool,
    usize,
    Option<Stamp>,
    Option<Stamp>,
    u64,
);

/// Everything observable about the tree's content (refusal counters excluded).
#[derive(Debug, PartialEq)]
struct Snapshot {
    frames: Vec<FrameId>,
    edges: Vec<EdgeRow>,
    text: String,
}

fn snapshot(tree: &FrameTree) -> Snapshot {
    let mut frames = tree.frames();
    frames.sort();
    Snapshot {
        frames,
        edges: tree
            .edges()
            .iter()
            .map(|e| {
                (
                    e.child,
                    e.parent,
                    e.is_static,
                    e.buffered,
                    e.most_recent,
                    e.oldest,
                    e.inserted,
                )
            })
            .collect(),
        text: tree.text_tree(),
    }
}

fn check_finite(t: &Transform) {
    assert!(
        t.linear().iter().all(|v| v.is_finite())
            && t.translation_given().iter().all(|v| v.is_finite()),
        "an Ok lookup holds a non-finite number: {t}"
    );
}

fn check_outputs(tree: &FrameTree) {
    let frames = tree.frames();
    let text = tree.text_tree();
    assert_eq!(text.lines().count(), frames.len(), "{text}");
    let edges = tree.edges();
    let yaml = tree.summary_yaml();
    assert_eq!(
        yaml.lines().filter(|l| l.starts_with("  parent: ")).count(),
        edges.len()
    );
    let dot = tree.to_dot();
    assert_eq!(
        dot.lines().filter(|l| l.contains(" -> ")).count(),
        edges.len()
    );
}

/// Runs one operation; returns whether it may have changed the tree.
fn step(tree: &FrameTree, u: &mut Unstructured<'_>, invalid_config: bool) -> Result<bool> {
    let mutated = match u.int_in_range(0..=11)? {
        0 | 1 => {
            let is_static = u.arbitrary()?;
            let Some(t) = transform(u, is_static)? else {
                return Ok(false);
            };
            let result = if is_static {
                tree.set_static_transform(&t)
            } else {
                tree.set_transform(&t)
            };
            if invalid_config {
                assert!(
                    matches!(result, Err(TreeError::InvalidConfig { .. })),
                    "{result:?}"
                );
            }
            result.is_ok()
        }
        2 => {
            let Some(t) = transform(u, false)? else {
                return Ok(false);
            };
            tree.reparent(&t).is_ok()
        }
        3 | 4 => {
            let spec = EdgeSpec {
                unit: unit(u)?,
                authority: None,
                is_static: u.ratio(1, 4)?,
            };
            let Ok(handle) = tree.edge_handle(name(u)?.as_str(), name(u)?.as_str(), spec) else {
                return Ok(false);
            };
            let count = u.int_in_range(1..=4)?;
            let mut samples = Vec::new();
            for _ in 0..count {
                samples.push(EdgeSample {
                    stamp: stamp(u)?,
                    rotation_xyzw: quaternion(u)?,
                    translation: [number(u)?, number(u)?, number(u)?],
                });
            }
            if count == 1 {
                let _ = tree.insert(&handle, &samples[0]);
            } else {
                let report = tree.insert_batch(&handle, &samples);
                assert_eq!(report.inserted + report.refused.len(), samples.len());
            }
            // A handle may create its (empty) edge: always compare afresh.
            true
        }
        5 | 6 => {
            let (target, source, at) = (name(u)?, name(u)?, lookup_time(u)?);
            let found = tree.lookup(target.as_str(), source.as_str(), at);
            if let Ok(t) = &found {
                check_finite(t);
            }
            let traced = tree.lookup_traced(target.as_str(), source.as_str(), at);
            assert_eq!(found.is_ok(), traced.is_ok(), "{found:?} vs {traced:?}");
            assert_eq!(
                tree.can_transform(target.as_str(), source.as_str(), at),
                found.is_ok()
            );
            if let (Ok(t), Ok(s)) = (FrameId::new(&target), FrameId::new(&source)) {
                let pose = tree.lookup_pose(t, s, at);
                assert_eq!(pose.is_ok(), found.is_ok());
            }
            false
        }
        7 => {
            let (target, source, fixed) = (name(u)?, name(u)?, name(u)?);
            let (target_time, source_time) = (lookup_time(u)?, lookup_time(u)?);
            if let Ok(t) = tree.lookup_at_times(
                target.as_str(),
                target_time,
                source.as_str(),
                source_time,
                fixed.as_str(),
            ) {
                check_finite(&t);
            }
            false
        }
        8 => {
            let (target, source) = (name(u)?, name(u)?);
            let _ = tree.chain(target.as_str(), source.as_str());
            let _ = tree.latest_common_time(target.as_str(), source.as_str());
            let _ = tree.parent_of(target.as_str());
            if let Ok(t) = tree.lookup_wait(
                target.as_str(),
                source.as_str(),
                LookupTime::Latest,
                Duration::ZERO,
            ) {
                check_finite(&t);
            }
            false
        }
        _ => {
            check_outputs(tree);
            false
        }
    };
    Ok(mutated)
}

fn drive(data: &[u8]) -> Result<()> {
    let mut u = Unstructured::new(data);
    let config = if u.ratio(1, 5)? {
        TreeConfig {
            cache_window_ns: match u.int_in_range(0..=2)? {
                0 => u.arbitrary()?,
                1 => i64::MAX,
                _ => u.int_in_range(-2..=30)?,
            },
            max_samples_per_edge: u.arbitrary::<Option<u8>>()?.map(usize::from),
        }
    } else {
        TreeConfig::default()
    };
    let invalid_config = config.validate().is_err();
    let tree = FrameTree::with_config(config);
    while !u.is_empty() {
        let before = snapshot(&tree);
        let mutated = step(&tree, &mut u, invalid_config)?;
        if !mutated {
            assert_eq!(
                snapshot(&tree),
                before,
                "a refused or read-only operation changed the tree"
            );
        }
        if invalid_config {
            assert!(tree.frames().is_empty());
        }
    }
    check_outputs(&tree);
    Ok(())
}

/// Runs the operations `data` encodes; input that runs out mid-operation ends the run.
pub fn run(data: &[u8]) {
    let _ = drive(data);
}
