//! The benchmark workloads, shared by the tree and recorder benchmarks: chains and a wide
//! tree with non-trivial rotations, 100 Hz samples and a different time phase per edge.

#![allow(dead_code)] // each benchmark binary uses part of it

use frame_audit::tree::{EdgeHandle, EdgeSample, EdgeSpec, FrameTree, Pose};
use frame_audit::{FrameId, Stamp};

pub const PERIOD_NS: i64 = 10_000_000; // 100 Hz
pub const START_NS: i64 = 1_000_000_000;

/// A small deterministic generator (xorshift64*), so every run measures the same data.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// One edge's samples: it rotates about its own axis at its own rate and wobbles in
/// translation, sampled every 10 ms from its own phase.
pub struct EdgeData {
    pub parent: FrameId,
    pub child: FrameId,
    pub stamps_ns: Vec<i64>,
    pub poses: Vec<Pose>,
}

impl EdgeData {
    pub fn generate(parent: FrameId, child: FrameId, samples: usize, rng: &mut Rng) -> EdgeData {
        let axis = {
            let v = [
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-3);
            v.map(|x| x / n)
        };
        let angle0 = rng.range(-3.0, 3.0);
        let rate = rng.range(0.5, 2.0);
        let base = [
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        ];
        let phase_ns = (rng.next_u64() % PERIOD_NS as u64) as i64;
        let mut stamps_ns = Vec::with_capacity(samples);
        let mut poses = Vec::with_capacity(samples);
        for k in 0..samples {
            let t_ns = START_NS + phase_ns + k as i64 * PERIOD_NS;
            let t = t_ns as f64 * 1e-9;
            let half = (angle0 + rate * t) / 2.0;
            let (s, c) = half.sin_cos();
            stamps_ns.push(t_ns);
            poses.push(Pose {
                rotation_xyzw: [axis[0] * s, axis[1] * s, axis[2] * s, c],
                translation_m: [
                    base[0] + 0.1 * (3.0 * t).sin(),
                    base[1] + 0.1 * (2.0 * t).cos(),
                    base[2],
                ],
            });
        }
        EdgeData {
            parent,
            child,
            stamps_ns,
            poses,
        }
    }

    pub fn sample(&self, k: usize) -> EdgeSample {
        EdgeSample {
            stamp: Stamp::from_nanos(self.stamps_ns[k]),
            rotation_xyzw: self.poses[k].rotation_xyzw,
            translation: self.poses[k].translation_m,
        }
    }

    /// The two samples around `t_ns` and the factor between them (the floor's input).
    pub fn bracket(&self, t_ns: i64) -> (Pose, Pose, f64) {
        let later = self
            .stamps_ns
            .partition_point(|&s| s <= t_ns)
            .min(self.stamps_ns.len() - 1);
        let earlier = later.saturating_sub(1);
        let (s0, s1) = (self.stamps_ns[earlier], self.stamps_ns[later]);
        let factor = if s1 == s0 {
            0.0
        } else {
            (t_ns - s0) as f64 / (s1 - s0) as f64
        };
        (self.poses[earlier], self.poses[later], factor)
    }

    pub fn oldest_ns(&self) -> i64 {
        self.stamps_ns[0]
    }

    pub fn newest_ns(&self) -> i64 {
        *self.stamps_ns.last().unwrap()
    }
}

pub fn frame(name: &str) -> FrameId {
    FrameId::new(name).unwrap()
}

/// A workload: edges (parent before child in the list) and the tree holding them.
pub struct Workload {
    pub edges: Vec<EdgeData>,
}

impl Workload {
    /// A chain `{prefix}0 -> {prefix}1 -> ... -> {prefix}n`.
    pub fn chain(prefix: &str, n_edges: usize, samples: usize, seed: u64) -> Workload {
        let mut rng = Rng::new(seed);
        let edges = (0..n_edges)
            .map(|i| {
                EdgeData::generate(
                    frame(&format!("{prefix}{i}")),
                    frame(&format!("{prefix}{}", i + 1)),
                    samples,
                    &mut rng,
                )
            })
            .collect();
        Workload { edges }
    }

    /// `frames` frames with random parents, depth at most `max_depth` (frame 0 is the root).
    pub fn wide(
        prefix: &str,
        frames: usize,
        max_depth: usize,
        samples: usize,
        seed: u64,
    ) -> Workload {
        let mut rng = Rng::new(seed);
        let mut depth = vec![0usize];
        let mut edges = Vec::new();
        for child in 1..frames {
            let parent = loop {
                let p = rng.below(child);
                if depth[p] < max_depth {
                    break p;
                }
            };
            depth.push(depth[parent] + 1);
            edges.push(EdgeData::generate(
                frame(&format!("{prefix}{parent}")),
                frame(&format!("{prefix}{child}")),
                samples,
                &mut rng,
            ));
        }
        Workload { edges }
    }

    pub fn handles(&self, tree: &FrameTree) -> Vec<EdgeHandle> {
        self.edges
            .iter()
            .map(|e| {
                tree.edge_handle(e.parent, e.child, EdgeSpec::default())
                    .unwrap()
            })
            .collect()
    }

    /// Inserts every sample in time order across edges, as publishers would.
    pub fn fill(&self, tree: &FrameTree) {
        let handles = self.handles(tree);
        let samples = self.edges[0].stamps_ns.len();
        for k in 0..samples {
            for (edge, handle) in self.edges.iter().zip(&handles) {
                tree.insert(handle, &edge.sample(k)).unwrap();
            }
        }
    }

    pub fn tree(&self) -> FrameTree {
        let tree = FrameTree::new();
        self.fill(&tree);
        tree
    }

    /// Times inside every edge's buffered range.
    pub fn random_times(&self, count: usize, seed: u64) -> Vec<i64> {
        let lo = self.edges.iter().map(EdgeData::oldest_ns).max().unwrap();
        let hi = self.edges.iter().map(EdgeData::newest_ns).min().unwrap();
        let mut rng = Rng::new(seed);
        (0..count)
            .map(|_| lo + (rng.unit() * (hi - lo) as f64) as i64)
            .collect()
    }

    /// The edge whose child is `frame`, if any.
    pub fn edge_above(&self, frame: FrameId) -> Option<&EdgeData> {
        self.edges.iter().find(|e| e.child == frame)
    }

    /// The edges from `source` up to the common ancestor (source side) and from `target`
    /// up to it (target side), as the tree walks them.
    pub fn path(&self, target: FrameId, source: FrameId) -> (Vec<&EdgeData>, Vec<&EdgeData>) {
        let ancestors = |mut f: FrameId| {
            let mut up = vec![f];
            while let Some(e) = self.edge_above(f) {
                f = e.parent;
                up.push(f);
            }
            up
        };
        let (from_source, from_target) = (ancestors(source), ancestors(target));
        let lca = *from_source
            .iter()
            .find(|f| from_target.contains(f))
            .unwrap();
        let side = |chain: &[FrameId]| {
            chain
                .iter()
                .take_while(|&&f| f != lca)
                .map(|&f| self.edge_above(f).unwrap())
                .collect::<Vec<_>>()
        };
        (side(&from_source), side(&from_target))
    }
}

/// Everything the interpolation floor needs for one lookup: each edge's two bracketing
/// samples and factor, source side and target side, in walk order.
pub struct FloorCase {
    pub source_side: Vec<(Pose, Pose, f64)>,
    pub target_side: Vec<(Pose, Pose, f64)>,
}

impl FloorCase {
    pub fn new(workload: &Workload, target: FrameId, source: FrameId, t_ns: i64) -> FloorCase {
        let (source_edges, target_edges) = workload.path(target, source);
        FloorCase {
            source_side: source_edges.iter().map(|e| e.bracket(t_ns)).collect(),
            target_side: target_edges.iter().map(|e| e.bracket(t_ns)).collect(),
        }
    }
}

fn accumulate(side: &[(Pose, Pose, f64)]) -> Option<Pose> {
    let mut acc: Option<Pose> = None;
    for (a, b, factor) in side {
        let pose = a.interpolate(b, *factor);
        acc = Some(match acc {
            Some(below) => pose.compose(&below),
            None => pose,
        });
    }
    acc
}

/// The interpolation floor: the tree's own interpolation and composition code on samples
/// handed over directly, with no lookup structure.
#[inline(never)]
pub fn interpolation_floor(case: &FloorCase) -> Pose {
    match (accumulate(&case.target_side), accumulate(&case.source_side)) {
        (None, None) => Pose::IDENTITY,
        (None, Some(s)) => s,
        (Some(t), None) => t.inverse(),
        (Some(t), Some(s)) => t.inverse().compose(&s),
    }
}

/// The composition floor: the chain composed from poses handed over directly.
#[inline(never)]
pub fn composition_floor(poses: &[Pose]) -> Pose {
    let mut acc = poses[0];
    for pose in &poses[1..] {
        acc = pose.compose(&acc);
    }
    acc
}
