//! Scoring and ranking: every candidate on every edge, the stale-sample search, and (when
//! no single candidate fits) pairs of candidates on two edges.
//!
//! The chain is split at each hop once: the point before the hop (pushed through the
//! stored hops below it) and the expected and observed points pulled back into the frame
//! after the hop (through the inverse of the stored hops above it). A hypothesis on one
//! edge then costs one pose application and a distance per point, whatever the length of
//! the chain; rigid hops preserve distances, so the residual is the same as in the target
//! frame.

use std::cmp::Ordering;

use super::KnownPoint;
use super::chain::{Chain, Clamp};
use super::correction::{self, Candidate};
use super::mistake::Mistake;
use super::provenance::Provenance;
use super::result::{Companion, Hypothesis, Parameters, StoredChain};
use crate::frame::FrameId;
use crate::tree::{FrameTree, HopDirection, Pose};

/// A point per hop: the stored point before the hop, and the expected and observed
/// points in the frame after it.
#[derive(Debug, Clone, Copy)]
struct AtHop {
    before: [f64; 3],
    /// The stored point after the hop.
    after: [f64; 3],
    expected: [f64; 3],
    observed: [f64; 3],
}

/// The stale-sample variant of a scored candidate.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Stale {
    used_ns: i64,
    right_ns: i64,
    extrapolated: bool,
    /// For the reading "the program used the newest sample" (stored edge correct, query
    /// past the edge's data): the edge's right value at the query time, extrapolated,
    /// which the corrected points use (the change's own value is the program's).
    right_value: Option<Pose>,
}

/// A candidate with the edge's value undone (stored edge has the mistake) and applied
/// (the program made it).
struct Variant {
    candidate: Candidate,
    undone: Option<Pose>,
    applied: Option<Pose>,
}

impl Variant {
    fn value(&self, reading: StoredChain) -> Option<Pose> {
        match reading {
            StoredChain::HasMistake => self.undone,
            StoredChain::Correct => self.applied,
        }
    }
}

/// What changed on one edge.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Change {
    hop: usize,
    candidate: Candidate,
    stale: Option<Stale>,
    /// The edge's value `parent_from_child` in the chain the hypothesis changes: the
    /// true value (stored chain has the mistake) or the program's (stored is correct).
    value: Pose,
}

#[derive(Debug, Clone, PartialEq)]
struct Scored {
    changes: Vec<Change>,
    reading: StoredChain,
    residual_m: f64,
}

pub(crate) struct Scorer<'a> {
    tree: &'a FrameTree,
    chain: &'a Chain,
    provenance: &'a Provenance,
    /// The stored hops as applied.
    hops: Vec<Pose>,
    /// `[hop * points + point]`.
    at_hop: Vec<AtHop>,
    points: usize,
    /// Sum over points of |stored - observed|^2: what a reading that keeps the stored
    /// chain as the program's leaves unexplained.
    stored_vs_observed: f64,
    /// Sum over points of |stored - expected|^2.
    stored_vs_expected: f64,
    /// Whether any observed point differs from the stored chain's, so the reading "the
    /// stored chain is correct" can do better than no change at all.
    try_correct_reading: bool,
    /// Whether the observed points were given (not taken from the stored chain): only
    /// then is "the program used the newest sample" a reading the points can support.
    observed_given: bool,
    /// Per hop, the checks that fail on the edge's stored value (see `edge_checks.rs`):
    /// they break ties. Empty until [`Scorer::with_edge_checks`].
    edge_checks: Vec<Vec<&'static str>>,
}

/// `pose^-1 * x`, without building the inverse: `R^T (x - t)`.
#[inline]
fn inverse_apply(pose: &Pose, x: [f64; 3]) -> [f64; 3] {
    let t = pose.translation_m;
    let [qx, qy, qz, qw] = pose.rotation_xyzw;
    let conjugate = Pose {
        rotation_xyzw: [-qx, -qy, -qz, qw],
        translation_m: [0.0; 3],
    };
    conjugate.rotate([x[0] - t[0], x[1] - t[1], x[2] - t[2]])
}

fn squared_distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    let (x, y, z) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    x * x + y * y + z * z
}

/// An observed point this close (squared, metres^2: a micrometre) to the stored chain's
/// is the stored chain's own answer, given back: rounding, not a second reading.
const SAME_POINT_SQUARED_M: f64 = 1e-12;

/// Below this squared displacement (metres^2) a changed edge moves no point: the
/// hypothesis changes nothing and is left out.
const NO_OP_SQUARED_M: f64 = 1e-18;

impl<'a> Scorer<'a> {
    /// Splits the chain at every hop for the points `(source, expected, observed)`.
    pub(crate) fn new(
        tree: &'a FrameTree,
        chain: &'a Chain,
        provenance: &'a Provenance,
        points: &[KnownPoint],
    ) -> Scorer<'a> {
        let hops: Vec<Pose> = chain.edges.iter().map(|e| e.hop(&e.value)).collect();
        let n = hops.len();
        // above[k]: from the frame after hop k to the target frame, inverted.
        let mut target_from_after = vec![Pose::IDENTITY; n];
        for k in (0..n.saturating_sub(1)).rev() {
            target_from_after[k] = target_from_after[k + 1].compose(&hops[k + 1]);
        }
        let after_from_target: Vec<Pose> = target_from_after.iter().map(Pose::inverse).collect();
        let mut at_hop = vec![
            AtHop {
                before: [0.0; 3],
                after: [0.0; 3],
                expected: [0.0; 3],
                observed: [0.0; 3],
            };
            n * points.len()
        ];
        let (mut stored_vs_observed, mut stored_vs_expected) = (0.0, 0.0);
        let mut try_correct_reading = false;
        let observed_given = points.iter().any(|p| p.observed_m.is_some());
        for (i, point) in points.iter().enumerate() {
            let (source, expected, observed) = (point.source_m, point.expected_m, point.observed_m);
            let mut x = source;
            for (k, hop) in hops.iter().enumerate() {
                let slot = &mut at_hop[k * points.len() + i];
                slot.before = x;
                x = hop.apply_point(x);
                slot.after = x;
            }
            let observed_m = observed.unwrap_or(x);
            try_correct_reading |=
                observed.is_some() && squared_distance(observed_m, x) > SAME_POINT_SQUARED_M;
            stored_vs_observed += squared_distance(x, observed_m);
            stored_vs_expected += squared_distance(x, expected);
            for (k, back) in after_from_target.iter().enumerate() {
                let slot = &mut at_hop[k * points.len() + i];
                slot.expected = back.apply_point(expected);
                slot.observed = back.apply_point(observed_m);
            }
        }
        Scorer {
            tree,
            chain,
            provenance,
            hops,
            at_hop,
            points: points.len(),
            stored_vs_observed,
            stored_vs_expected,
            try_correct_reading,
            observed_given,
            edge_checks: Vec::new(),
        }
    }

    /// The checks that fail on each hop's edge, to break ties with.
    pub(crate) fn with_edge_checks(mut self, edge_checks: Vec<Vec<&'static str>>) -> Self {
        self.edge_checks = edge_checks;
        self
    }

    fn rms(&self, sum_squared: f64) -> f64 {
        (sum_squared / self.points.max(1) as f64).sqrt()
    }

    /// For the hop `k` replaced by `hop`: the sums of squared distances to the expected
    /// and the observed points, and how far the points moved.
    #[inline]
    fn sums(&self, k: usize, hop: &Pose) -> (f64, f64, f64) {
        self.sums_by(k, |x| hop.apply_point(x))
    }

    /// [`Scorer::sums`] for a hop given as a function (the stale search applies a
    /// sample's inverse without building it).
    #[inline]
    fn sums_by(&self, k: usize, hop: impl Fn([f64; 3]) -> [f64; 3]) -> (f64, f64, f64) {
        let (mut to_expected, mut to_observed, mut moved) = (0.0, 0.0, 0.0);
        for slot in &self.at_hop[k * self.points..(k + 1) * self.points] {
            let y = hop(slot.before);
            to_expected += squared_distance(y, slot.expected);
            to_observed += squared_distance(y, slot.observed);
            moved += squared_distance(y, slot.after);
        }
        (to_expected, to_observed, moved)
    }

    /// The best reading of one change and its residual, or `None` for a no-op.
    fn score_change(
        &self,
        k: usize,
        true_value: Option<Pose>,
        program_value: Option<Pose>,
    ) -> [Option<(StoredChain, f64, Pose)>; 2] {
        let edge = &self.chain.edges[k];
        let mut out = [None, None];
        if let Some(value) = true_value {
            let (to_expected, _, moved) = self.sums(k, &edge.hop(&value));
            if moved > NO_OP_SQUARED_M {
                out[0] = Some((
                    StoredChain::HasMistake,
                    self.rms(to_expected + self.stored_vs_observed),
                    value,
                ));
            }
        }
        if self.try_correct_reading
            && let Some(value) = program_value
        {
            let (_, to_observed, moved) = self.sums(k, &edge.hop(&value));
            if moved > NO_OP_SQUARED_M {
                out[1] = Some((
                    StoredChain::Correct,
                    self.rms(to_observed + self.stored_vs_expected),
                    value,
                ));
            }
        }
        out
    }

    /// Every single-edge hypothesis, best reading each, unsorted.
    fn singles(&self) -> Vec<Scored> {
        let mut out = Vec::new();
        for (k, edge) in self.chain.edges.iter().enumerate() {
            let provenance = self.provenance.get(edge.parent, edge.child);
            for candidate in correction::closed_form_candidates(
                edge.parent.as_str(),
                edge.child.as_str(),
                provenance,
            ) {
                let true_value = correction::undo(&candidate, &edge.value, provenance);
                let program_value = correction::apply(&candidate, &edge.value, provenance);
                let best = self
                    .score_change(k, true_value, program_value)
                    .into_iter()
                    .flatten()
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                if let Some((reading, residual_m, value)) = best {
                    out.push(Scored {
                        changes: vec![Change {
                            hop: k,
                            candidate,
                            stale: None,
                            value,
                        }],
                        reading,
                        residual_m,
                    });
                }
            }
            if let Some(stale) = self.stale_search(k) {
                out.push(stale);
            }
        }
        out
    }

    /// The best stamp for edge `k`: every buffered sample in both readings, and the
    /// extrapolated value when the query time is past the edge's data.
    fn stale_search(&self, k: usize) -> Option<Scored> {
        let edge = &self.chain.edges[k];
        if edge.is_static {
            return None;
        }
        let query_ns = self.chain.query_ns;
        let mut best: Option<Scored> = None;
        let mut consider = |reading: StoredChain, residual_m: f64, value: Pose, stale: Stale| {
            if best.as_ref().is_none_or(|b| residual_m < b.residual_m) {
                best = Some(Scored {
                    changes: vec![Change {
                        hop: k,
                        candidate: Candidate::plain(Mistake::StaleTimestamp),
                        stale: Some(stale),
                        value,
                    }],
                    reading,
                    residual_m,
                });
            }
        };
        // The stored edge is right and the program used its newest sample for a time
        // past it (it skipped the extrapolation check): the chain it used is the stored
        // one, so the observed half is how exactly the stored chain reproduces the
        // observed points; the expected half is what the edge's motion cannot account for
        // (`beyond_motion`), since its right value at the query time is in no buffer.
        // It is never worse than the reading below (the excess beyond the motion is at
        // most the distance to the extrapolated point), so it replaces it: the observed
        // points say the program used the newest sample.
        let mut newest_offered = false;
        if self.observed_given
            && let (Some(Clamp::PastNewest(newest_ns)), Some(right)) =
                (edge.clamp, edge.extrapolated)
            && let Some(beyond) = self.beyond_motion(k, &right)
        {
            let stale = Stale {
                used_ns: newest_ns,
                right_ns: query_ns,
                extrapolated: true,
                right_value: Some(right),
            };
            let residual_m = self.rms(self.stored_vs_observed + beyond);
            consider(StoredChain::Correct, residual_m, edge.value, stale);
            newest_offered = true;
        }
        if !newest_offered
            && let (Some(Clamp::PastNewest(newest_ns)), Some(value)) =
                (edge.clamp, edge.extrapolated)
        {
            let [has_mistake, _] = self.score_change(k, Some(value), None);
            if let Some((reading, residual_m, value)) = has_mistake {
                let stale = Stale {
                    used_ns: newest_ns,
                    right_ns: query_ns,
                    extrapolated: true,
                    right_value: None,
                };
                consider(reading, residual_m, value, stale);
            }
        }
        let evaluated_ns = match edge.clamp {
            Some(Clamp::PastNewest(ns) | Clamp::BeforeOldest(ns)) => ns,
            None => query_ns,
        };
        // The best sample per reading, compared by the squared sums (the constant part
        // of each reading is the same for every sample, so no root per sample).
        let down = edge.direction == HopDirection::Down;
        let mut best_has_mistake: Option<(f64, i64, Pose)> = None;
        let mut best_correct: Option<(f64, i64, Pose)> = None;
        let keep = |slot: &mut Option<(f64, i64, Pose)>, sum: f64, stamp_ns: i64, pose: &Pose| {
            if slot.is_none_or(|(b, _, _)| sum < b) {
                *slot = Some((sum, stamp_ns, *pose));
            }
        };
        self.chain.for_each_sample(self.tree, k, |stamp_ns, pose| {
            let (to_expected, to_observed, moved) = if down {
                self.sums_by(k, |x| inverse_apply(pose, x))
            } else {
                self.sums_by(k, |x| pose.apply_point(x))
            };
            if moved <= NO_OP_SQUARED_M {
                return;
            }
            keep(&mut best_has_mistake, to_expected, stamp_ns, pose);
            if self.try_correct_reading {
                keep(&mut best_correct, to_observed, stamp_ns, pose);
            }
        });
        // Stored chain has the mistake: the edge should have been read at that stamp.
        if let Some((sum, stamp_ns, pose)) = best_has_mistake {
            let stale = Stale {
                used_ns: evaluated_ns,
                right_ns: stamp_ns,
                extrapolated: false,
                right_value: None,
            };
            let residual_m = self.rms(sum + self.stored_vs_observed);
            consider(StoredChain::HasMistake, residual_m, pose, stale);
        }
        // Stored chain is right: the program read that (older) sample.
        if let Some((sum, stamp_ns, pose)) = best_correct {
            let stale = Stale {
                used_ns: stamp_ns,
                right_ns: evaluated_ns,
                extrapolated: false,
                right_value: None,
            };
            let residual_m = self.rms(sum + self.stored_vs_expected);
            consider(StoredChain::Correct, residual_m, pose, stale);
        }
        best
    }

    /// For edge `k` past its data, whose right value at the query time is estimated by
    /// `right` (its motion continued at the velocity of its two newest samples): the sum
    /// over points of the squared distance by which each expected point lies beyond that
    /// motion. Where the edge really got to after its data is unknown (the robot may have
    /// sped up, slowed or turned), so an expected point counts against the reading only
    /// as far as it lies further from the extrapolated point than the extrapolation moved
    /// the point from the newest sample: a miss of the size of the edge's motion is
    /// accounted for, a miss far larger than it (a unit mistake's) is not. `None` when the
    /// extrapolation moves no point (an edge at rest tells nothing about motion).
    fn beyond_motion(&self, k: usize, right: &Pose) -> Option<f64> {
        let hop = self.chain.edges[k].hop(right);
        let (mut beyond, mut moved) = (0.0, 0.0);
        for slot in &self.at_hop[k * self.points..(k + 1) * self.points] {
            let y = hop.apply_point(slot.before);
            let motion_squared = squared_distance(y, slot.after);
            moved += motion_squared;
            let excess =
                (squared_distance(y, slot.expected).sqrt() - motion_squared.sqrt()).max(0.0);
            beyond += excess * excess;
        }
        (moved > NO_OP_SQUARED_M).then_some(beyond)
    }

    /// Pairs of closed-form candidates on two different edges, in one reading each.
    fn pairs(&self) -> Vec<Scored> {
        let n = self.chain.edges.len();
        let per_edge: Vec<Vec<Variant>> = self
            .chain
            .edges
            .iter()
            .map(|edge| {
                let provenance = self.provenance.get(edge.parent, edge.child);
                correction::closed_form_candidates(
                    edge.parent.as_str(),
                    edge.child.as_str(),
                    provenance,
                )
                .into_iter()
                .map(|candidate| Variant {
                    candidate,
                    undone: correction::undo(&candidate, &edge.value, provenance),
                    applied: correction::apply(&candidate, &edge.value, provenance),
                })
                .collect()
            })
            .collect();
        let mut readings = vec![StoredChain::HasMistake];
        if self.try_correct_reading {
            readings.push(StoredChain::Correct);
        }
        let mut out = Vec::new();
        for j in 0..n {
            for k in j + 1..n {
                for reading in &readings {
                    for first in &per_edge[j] {
                        let Some(first_value) = first.value(*reading) else {
                            continue;
                        };
                        let first_hop = self.chain.edges[j].hop(&first_value);
                        // The points just below hop k with hop j changed.
                        let below_k: Vec<[f64; 3]> = (0..self.points)
                            .map(|i| {
                                let mut x =
                                    first_hop.apply_point(self.at_hop[j * self.points + i].before);
                                for hop in &self.hops[j + 1..k] {
                                    x = hop.apply_point(x);
                                }
                                x
                            })
                            .collect();
                        for second in &per_edge[k] {
                            let Some(second_value) = second.value(*reading) else {
                                continue;
                            };
                            let second_hop = self.chain.edges[k].hop(&second_value);
                            let mut sum = 0.0;
                            let mut moved = 0.0;
                            for (i, x) in below_k.iter().enumerate() {
                                let slot = &self.at_hop[k * self.points + i];
                                let y = second_hop.apply_point(*x);
                                moved += squared_distance(y, self.hops[k].apply_point(slot.before));
                                sum += match reading {
                                    StoredChain::HasMistake => squared_distance(y, slot.expected),
                                    StoredChain::Correct => squared_distance(y, slot.observed),
                                };
                            }
                            if moved <= NO_OP_SQUARED_M {
                                continue;
                            }
                            let constant = match reading {
                                StoredChain::HasMistake => self.stored_vs_observed,
                                StoredChain::Correct => self.stored_vs_expected,
                            };
                            out.push(Scored {
                                changes: vec![
                                    Change {
                                        hop: j,
                                        candidate: first.candidate,
                                        stale: None,
                                        value: first_value,
                                    },
                                    Change {
                                        hop: k,
                                        candidate: second.candidate,
                                        stale: None,
                                        value: second_value,
                                    },
                                ],
                                reading: *reading,
                                residual_m: self.rms(sum + constant),
                            });
                        }
                    }
                }
            }
        }
        out
    }

    /// Where the chain puts each point with `changes` made (target frame).
    fn points_with(&self, changes: &[Change], sources: &[[f64; 3]]) -> Vec<[f64; 3]> {
        sources
            .iter()
            .map(|&p| self.points_with_from(changes, 0, p))
            .collect()
    }

    /// The origins of the path's frames (source first) in the target frame, with
    /// `changes` made.
    fn origins_with(&self, changes: &[Change]) -> Vec<[f64; 3]> {
        (0..=self.hops.len())
            .map(|start| self.points_with_from(changes, start, [0.0; 3]))
            .collect()
    }

    fn points_with_from(&self, changes: &[Change], start: usize, mut x: [f64; 3]) -> [f64; 3] {
        for (k, (edge, stored)) in self
            .chain
            .edges
            .iter()
            .zip(&self.hops)
            .enumerate()
            .skip(start)
        {
            x = match changes.iter().find(|c| c.hop == k) {
                Some(change) => edge.hop(&change.value).apply_point(x),
                None => stored.apply_point(x),
            };
        }
        x
    }

    /// Where the right chain of a reading whose stored edge is correct puts each point:
    /// the stored chain's points, or, when the program used an edge's newest sample past
    /// its data, the chain with that edge's extrapolated value.
    fn right_points(&self, s: &Scored, sources: &[[f64; 3]], stored: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let right: Vec<Change> = s
            .changes
            .iter()
            .filter_map(|c| {
                let value = c.stale?.right_value?;
                Some(Change { value, ..*c })
            })
            .collect();
        if right.is_empty() {
            stored.to_vec()
        } else {
            self.points_with(&right, sources)
        }
    }

    fn parameters(&self, change: &Change, reading: StoredChain) -> Parameters {
        let mut p = Parameters::new(reading);
        p.axis = change.candidate.axis;
        p.side = change.candidate.side;
        p.translation_scale = change.candidate.mistake.translation_scale();
        if let Some(stale) = change.stale {
            p.stamp_used_ns = Some(stale.used_ns);
            p.stamp_right_ns = Some(stale.right_ns);
            p.stale_by_ns = Some(stale.right_ns - stale.used_ns);
            p.extrapolated = Some(stale.extrapolated);
        }
        p
    }

    fn edge_frames(&self, change: &Change) -> (FrameId, FrameId) {
        let edge = &self.chain.edges[change.hop];
        (edge.parent, edge.child)
    }

    /// Ranks and keeps the best `keep`, with confidences and corrected points.
    fn ranked(
        &self,
        mut scored: Vec<Scored>,
        keep: usize,
        residual_before_m: f64,
        floor_m: f64,
        sources: &[[f64; 3]],
        stored: &[[f64; 3]],
    ) -> Vec<Hypothesis> {
        // A stamp picked among the buffer's samples can fit a noisy point by chance; it
        // is ranked as if its residual were one noise floor worse (added in quadrature).
        // Closed forms and the extrapolation are single candidates and rank as they fit.
        let key = |s: &Scored| {
            if s.changes
                .iter()
                .any(|c| c.stale.is_some_and(|st| !st.extrapolated))
            {
                s.residual_m.hypot(floor_m)
            } else {
                s.residual_m
            }
        };
        // A hypothesis that leaves the points further off than no change at all is no
        // alternative.
        scored.retain(|s| s.residual_m < residual_before_m);
        let edge_checks = &self.edge_checks;
        // The checks that fail on the edges a hypothesis changes.
        let findings_of = |s: &Scored| -> Vec<&'static str> {
            let mut names: Vec<&'static str> = s
                .changes
                .iter()
                .flat_map(|c| edge_checks.get(c.hop).into_iter().flatten().copied())
                .collect();
            names.sort_unstable();
            names.dedup();
            names
        };
        // Keys equal to a nanometre are a tie (an exact tie is an equivalence the points
        // cannot split, not a rounding accident), broken first by the edges' own checks
        // (an edge whose checks fail is the likelier culprit), then by the catalogue's
        // order.
        let failing_edges = |s: &Scored| {
            s.changes
                .iter()
                .filter(|c| {
                    edge_checks
                        .get(c.hop)
                        .is_some_and(|names| !names.is_empty())
                })
                .count()
        };
        scored.sort_by_cached_key(|s| {
            (
                quantized(key(s)),
                std::cmp::Reverse(failing_edges(s)),
                order_key(s),
            )
        });
        let next_key = |i: usize| scored.get(i + 1).map_or(residual_before_m, key);
        scored
            .iter()
            .take(keep)
            .enumerate()
            .filter_map(|(i, s)| {
                let first = s.changes.first()?;
                let (parent, child) = self.edge_frames(first);
                let mut parameters = self.parameters(first, s.reading);
                if let Some(second) = s.changes.get(1) {
                    let (parent, child) = self.edge_frames(second);
                    parameters.together_with = Some(Box::new(Companion {
                        parent,
                        child,
                        mistake: second.candidate.mistake,
                        parameters: self.parameters(second, s.reading),
                    }));
                }
                let (this, next) = (key(s), next_key(i));
                // Every other hypothesis that fits exactly as well (ties are next to each
                // other once sorted), by rank, the ones `keep` cuts off too: a tie must
                // not read as a confident answer under a small `top`.
                let tied = |j: &usize| *j != i && quantized(key(&scored[*j])) == quantized(this);
                let tied_with: Vec<usize> = (0..scored.len()).filter(tied).map(|j| j + 1).collect();
                let previous_ties = i > 0 && tied(&(i - 1));
                let confidence = if previous_ties || quantized(next) <= quantized(this) {
                    0.0
                } else {
                    (1.0 - (this + floor_m) / (next + floor_m)).clamp(0.0, 1.0)
                };
                let changed = self.points_with(&s.changes, sources);
                let (corrected_m, with_mistake_m) = match s.reading {
                    StoredChain::HasMistake => (changed, stored.to_vec()),
                    StoredChain::Correct => (self.right_points(s, sources, stored), changed),
                };
                Some(Hypothesis {
                    parent,
                    child,
                    mistake: first.candidate.mistake,
                    parameters,
                    residual_before_m,
                    residual_after_m: s.residual_m,
                    confidence,
                    tied_with,
                    edge_findings: findings_of(s),
                    corrected_m,
                    with_mistake_m,
                    chain_origins_m: self.origins_with(&s.changes),
                })
            })
            .collect()
    }
}

/// Residuals in units of `TIE_M`, so equal residuals compare equal whatever the rounding.
fn quantized(residual_m: f64) -> i64 {
    (residual_m / TIE_M).round() as i64
}

/// Two residuals closer than this (metres) are a tie.
const TIE_M: f64 = 1e-9;

/// Ties are broken by the catalogue's order, then by the hop nearest the source.
fn order_key(s: &Scored) -> Vec<(Mistake, usize)> {
    s.changes
        .iter()
        .map(|c| (c.candidate.mistake, c.hop))
        .collect()
}

/// What the search found.
pub(crate) struct Ranking {
    pub(crate) explained: bool,
    pub(crate) hypotheses: Vec<Hypothesis>,
}

/// Singles first; pairs only when no single candidate fits within `tolerance_m`.
pub(crate) fn rank(
    scorer: &Scorer<'_>,
    tolerance_m: f64,
    keep: usize,
    search_pairs: bool,
    residual_before_m: f64,
    sources: &[[f64; 3]],
    stored: &[[f64; 3]],
) -> Ranking {
    let floor_m = tolerance_m / 4.0;
    let singles = scorer.singles();
    let best_single = singles
        .iter()
        .map(|s| s.residual_m)
        .min_by(|a, b| a.partial_cmp(b).unwrap_or(Ordering::Equal));
    if best_single.is_some_and(|r| r <= tolerance_m) || !search_pairs {
        let explained = best_single.is_some_and(|r| r <= tolerance_m);
        return Ranking {
            explained,
            hypotheses: scorer.ranked(singles, keep, residual_before_m, floor_m, sources, stored),
        };
    }
    let pairs = scorer.pairs();
    let best_pair = pairs
        .iter()
        .map(|s| s.residual_m)
        .fold(f64::INFINITY, f64::min);
    if best_pair <= tolerance_m {
        Ranking {
            explained: true,
            hypotheses: scorer.ranked(pairs, keep, residual_before_m, floor_m, sources, stored),
        }
    } else {
        Ranking {
            explained: false,
            hypotheses: scorer.ranked(singles, keep, residual_before_m, floor_m, sources, stored),
        }
    }
}
