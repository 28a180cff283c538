//! A model of tf2's `BufferCore` that keeps only what decides whether a lookup succeeds:
//! which stamps each frame's cache holds and the parent each sample names, never the
//! transform values.
//!
//! It is a line-by-line port of ROS Noetic's tf2 0.7.6 (`tf2/src/cache.cpp`,
//! `static_cache.cpp`, `buffer_core.cpp`; ROS 2 shares these semantics), so the sensor audit
//! gets the answer, and the reason, tf2 itself would give:
//!
//! - one cache per *child* frame, static or dynamic as its first accepted transform was;
//!   a static cache holds one sample and answers it at any time;
//! - a dynamic cache refuses a sample more than the cache length older than its newest
//!   (`TF_OLD_DATA`) or at a stamp it holds (`TF_REPEATED_DATA`), and after an insert drops
//!   every sample more than the cache length older than its newest;
//! - `findClosest`: time 0 is the newest sample; one sample answers only its own stamp
//!   ("only time Y is in the buffer"); otherwise a time past the newest is extrapolation
//!   into the future, before the oldest into the past; the parent is that of the newest
//!   sample at or before the time;
//! - `walkToTopParent`: from the source to its top, then from the target up to that top,
//!   with tf2's early outs, its order of errors (a failure on the target's side is reported
//!   before one on the source's side, which is reported before a missing connection), its
//!   1000-hop loop limit, and the latest common time for a lookup at time 0.
//!
//! Frames are numbers given by the caller; names (leading `/`, empty) are judged by the
//! caller, as `BufferCore::validateFrameId` judges them before the walk.

use std::collections::VecDeque;

/// tf2's `MAX_GRAPH_DEPTH`: a walk longer than this is taken for a loop.
const MAX_GRAPH_DEPTH: u32 = 1000;

/// Which extrapolation error a cache raises (the text of tf2's `ExtrapolationException`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Extrapolation {
    /// "... extrapolation ...s into the past. Requested time ... but the earliest data is
    /// at time ...".
    Past,
    /// "... extrapolation ...s into the future. Requested time ... but the latest data is
    /// at time ...".
    Future,
    /// "... extrapolation at time ..., but only time ... is in the buffer" (and an empty
    /// cache, which tf2 reports with no text).
    OnlyTime,
}

/// Why a lookup failed, as the exception `BufferCore::lookupTransform` throws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LookupFailure {
    /// `LookupException`: the walk met a loop (more than 1000 hops).
    Loop,
    /// `ConnectivityException`: the two frames are not in one tree at that time.
    NoPath,
    /// `ExtrapolationException`.
    Extrapolation(Extrapolation),
}

/// What a walk read from one frame: the walk depends on nothing else, so while none of
/// the frames it read changes, its answer cannot change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Read {
    /// The frame has no cache (a root, or a frame only ever named as a parent).
    NoCache,
    /// The cache answered the time with this parent.
    Parent(u32),
    /// The cache could not answer the time.
    Failed,
    /// The latest common time read the cache's newest sample (a lookup at time 0).
    Latest,
}

#[derive(Debug, Clone, PartialEq)]
enum Cache {
    Static {
        parent: u32,
    },
    Dynamic {
        /// `(stamp_ns, parent)`, oldest first (tf2 keeps them newest first; same set).
        samples: VecDeque<(i64, u32)>,
        /// The newest stamp past which the oldest sample is pruned (its stamp plus the cache
        /// length and the buffer's slack), kept here so an insert need not read the oldest
        /// sample, which is far from the newest in memory.
        prune_past_ns: i64,
        /// The newest stamp held (`i64::MIN` when none), for the same reason.
        newest_ns: i64,
    },
}

/// The frames of one buffer, by number.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tf2Buffer {
    cache_ns: i64,
    /// How much older than tf2 would keep a dynamic cache's oldest stamp may grow before it
    /// is pruned (0: pruned on every insert, as tf2 does). A buffer nobody looks up into
    /// yet may prune in batches, which spares a read of each cache's oldest sample per
    /// insert; [`Tf2Buffer::pruned_exactly`] gives the state tf2 would hold.
    prune_slack_ns: i64,
    /// Whether tf2 knows the frame (named by a transform it did not refuse outright).
    exists: Vec<bool>,
    caches: Vec<Option<Cache>>,
}

/// Drops the samples tf2 drops, those more than the cache length older than the newest,
/// and returns the newest stamp past which the oldest left is due (`slack_ns` later).
fn prune(samples: &mut VecDeque<(i64, u32)>, cache_ns: i64, slack_ns: i64) -> i64 {
    let newest = samples.back().map_or(i64::MIN, |&(s, _)| s);
    while samples
        .front()
        .is_some_and(|&(s, _)| s.saturating_add(cache_ns) < newest)
    {
        samples.pop_front();
    }
    samples.front().map_or(i64::MAX, |&(s, _)| {
        s.saturating_add(cache_ns).saturating_add(slack_ns)
    })
}

impl Tf2Buffer {
    /// An empty buffer whose dynamic caches keep `cache_ns` of stamps (tf2's `cache_time`).
    pub(crate) fn new(cache_ns: i64) -> Tf2Buffer {
        Tf2Buffer {
            cache_ns,
            prune_slack_ns: 0,
            exists: Vec::new(),
            caches: Vec::new(),
        }
    }

    /// This buffer, pruning its dynamic caches in batches of up to one cache length: for a
    /// buffer that is only inserted into until [`Tf2Buffer::pruned_exactly`] hands it over.
    /// What it refuses is unchanged (`TF_OLD_DATA` compares with the newest stamp only, and
    /// a stamp that passes it is newer than every sample tf2 would have dropped).
    pub(crate) fn pruning_in_batches(mut self) -> Tf2Buffer {
        self.prune_slack_ns = self.cache_ns;
        self
    }

    /// A copy holding exactly what tf2's buffer would, pruning on every insert from now on.
    pub(crate) fn pruned_exactly(&self) -> Tf2Buffer {
        let mut exact = self.clone();
        exact.prune_slack_ns = 0;
        for cache in exact.caches.iter_mut().flatten() {
            if let Cache::Dynamic {
                samples,
                prune_past_ns,
                ..
            } = cache
            {
                *prune_past_ns = prune(samples, exact.cache_ns, 0);
            }
        }
        exact
    }

    fn grow(&mut self, frame: u32) {
        let n = frame as usize + 1;
        if self.exists.len() < n {
            self.exists.resize(n, false);
            self.caches.resize(n, None);
        }
    }

    /// Whether tf2 knows this frame.
    pub(crate) fn exists(&self, frame: u32) -> bool {
        self.exists.get(frame as usize).copied().unwrap_or(false)
    }

    /// `BufferCore::setTransform` for a transform that passed its checks (names stripped
    /// of one `/`, not empty, not its own parent, no NaN, quaternion normalised): both
    /// frames become known, the child's cache is made if it has none, and the sample is
    /// inserted or refused as `insertData` does. Returns whether it was inserted.
    pub(crate) fn insert(
        &mut self,
        child: u32,
        parent: u32,
        stamp_ns: i64,
        is_static: bool,
    ) -> bool {
        self.grow(child.max(parent));
        let (cache_ns, slack_ns, c) = (self.cache_ns, self.prune_slack_ns, child as usize);
        if let Some(slot) = self.exists.get_mut(c) {
            *slot = true;
        }
        if let Some(slot) = self.exists.get_mut(parent as usize) {
            *slot = true;
        }
        let Some(slot) = self.caches.get_mut(c) else {
            return false;
        };
        let cache = slot.get_or_insert_with(|| {
            if is_static {
                Cache::Static { parent }
            } else {
                Cache::Dynamic {
                    samples: VecDeque::new(),
                    prune_past_ns: i64::MAX,
                    newest_ns: i64::MIN,
                }
            }
        });
        match cache {
            Cache::Static { parent: held } => {
                *held = parent;
                true
            }
            Cache::Dynamic {
                samples,
                prune_past_ns,
                newest_ns,
            } => {
                if !samples.is_empty() && *newest_ns > stamp_ns.saturating_add(cache_ns) {
                    return false; // TF_OLD_DATA
                }
                if samples.is_empty() || *newest_ns < stamp_ns {
                    // The common case, a stamp newer than every one held: appended, with no
                    // search (this runs for every transform of a bag with sensor topics).
                    samples.push_back((stamp_ns, parent));
                    *newest_ns = stamp_ns;
                } else {
                    let at = samples.partition_point(|&(s, _)| s < stamp_ns);
                    if samples.get(at).is_some_and(|&(s, _)| s == stamp_ns) {
                        return false; // TF_REPEATED_DATA
                    }
                    samples.insert(at, (stamp_ns, parent));
                }
                // A new oldest sample (the first, or one stamped before all) moves the
                // prune point earlier.
                *prune_past_ns = (*prune_past_ns)
                    .min(stamp_ns.saturating_add(cache_ns).saturating_add(slack_ns));
                if *newest_ns > *prune_past_ns {
                    *prune_past_ns = prune(samples, cache_ns, slack_ns);
                }
                true
            }
        }
    }

    /// Whether a dynamic cache can never again answer `time_ns`: its newest stamp is more
    /// than the cache length past it, so every stamp at or before it is dropped and would
    /// be refused.
    pub(crate) fn never_again(&self, frame: u32, time_ns: i64) -> bool {
        match self.caches.get(frame as usize) {
            Some(Some(Cache::Dynamic { samples, .. })) => samples
                .back()
                .is_some_and(|&(newest, _)| newest > time_ns.saturating_add(self.cache_ns)),
            _ => false,
        }
    }

    /// `TimeCacheInterface::getData` as the walk uses it: the parent at `time_ns`, or the
    /// extrapolation error. `None` when the frame has no cache.
    fn gather(&self, frame: u32, time_ns: i64) -> Option<Result<u32, Extrapolation>> {
        let cache = self.caches.get(frame as usize)?.as_ref()?;
        Some(match cache {
            Cache::Static { parent } => Ok(*parent),
            Cache::Dynamic { samples, .. } => find_closest(samples, time_ns),
        })
    }

    /// `getLatestTimeAndParent`: the newest sample's stamp (0 for a static cache) and
    /// parent. `None` when the frame has no cache.
    fn latest(&self, frame: u32) -> Option<(i64, u32)> {
        match self.caches.get(frame as usize)?.as_ref()? {
            Cache::Static { parent } => Some((0, *parent)),
            Cache::Dynamic { samples, .. } => samples.back().copied(),
        }
    }

    /// `BufferCore::lookupTransform(target, source, time)` after the frame names were
    /// validated (both known, not equal): `Ok` when tf2 would return a transform. Every
    /// frame the walk read is pushed on `reads`.
    pub(crate) fn lookup(
        &self,
        target: u32,
        source: u32,
        time_ns: i64,
        reads: &mut Vec<(u32, Read)>,
    ) -> Result<(), LookupFailure> {
        let mut time_ns = time_ns;
        if time_ns == 0 {
            time_ns = self.latest_common_time(target, source, reads)?;
        }
        self.walk(target, source, time_ns, reads)
    }

    /// `walkToTopParent` with `TransformAccum`, answers only.
    fn walk(
        &self,
        target: u32,
        source: u32,
        time_ns: i64,
        reads: &mut Vec<(u32, Read)>,
    ) -> Result<(), LookupFailure> {
        if source == target {
            return Ok(());
        }
        let mut frame = source;
        let mut depth = 0;
        let mut source_error: Option<Extrapolation> = None;
        // tf2 sets its top parent to each frame it leaves; the walk ends on the frame it
        // could not leave, which is that top.
        let top_parent = loop {
            match self.gather(frame, time_ns) {
                None => {
                    reads.push((frame, Read::NoCache));
                    break frame;
                }
                Some(Err(error)) => {
                    reads.push((frame, Read::Failed));
                    source_error = Some(error);
                    break frame;
                }
                Some(Ok(parent)) => {
                    reads.push((frame, Read::Parent(parent)));
                    if frame == target {
                        return Ok(());
                    }
                    frame = parent;
                    depth += 1;
                    if depth > MAX_GRAPH_DEPTH {
                        return Err(LookupFailure::Loop);
                    }
                }
            }
        };
        let mut frame = target;
        let mut depth = 0;
        while frame != top_parent {
            match self.gather(frame, time_ns) {
                None => {
                    reads.push((frame, Read::NoCache));
                    break;
                }
                Some(Err(error)) => {
                    reads.push((frame, Read::Failed));
                    return Err(LookupFailure::Extrapolation(error));
                }
                Some(Ok(parent)) => {
                    reads.push((frame, Read::Parent(parent)));
                    if frame == source {
                        return Ok(());
                    }
                    frame = parent;
                    depth += 1;
                    if depth > MAX_GRAPH_DEPTH {
                        return Err(LookupFailure::Loop);
                    }
                }
            }
        }
        if frame != top_parent {
            return Err(match source_error {
                Some(error) => LookupFailure::Extrapolation(error),
                None => LookupFailure::NoPath,
            });
        }
        Ok(())
    }

    /// `getLatestCommonTime` for two different known frames: the oldest of the newest
    /// stamps on the path (0 when every edge on it is static).
    fn latest_common_time(
        &self,
        target: u32,
        source: u32,
        reads: &mut Vec<(u32, Read)>,
    ) -> Result<i64, LookupFailure> {
        let mut chain: Vec<(i64, u32)> = Vec::new();
        let mut frame = source;
        let mut depth = 0;
        let mut common = i64::MAX;
        let zero_if_max = |t: i64| if t == i64::MAX { 0 } else { t };
        loop {
            reads.push((frame, Read::Latest));
            let Some((stamp, parent)) = self.latest(frame) else {
                break;
            };
            if stamp != 0 {
                common = common.min(stamp);
            }
            chain.push((stamp, parent));
            frame = parent;
            if frame == target {
                return Ok(zero_if_max(common));
            }
            depth += 1;
            if depth > MAX_GRAPH_DEPTH {
                return Err(LookupFailure::Loop);
            }
        }
        let mut frame = target;
        let mut depth = 0;
        let mut common = i64::MAX;
        let mut common_parent = None;
        loop {
            reads.push((frame, Read::Latest));
            let Some((stamp, parent)) = self.latest(frame) else {
                break;
            };
            if stamp != 0 {
                common = common.min(stamp);
            }
            if chain.iter().any(|&(_, p)| p == parent) {
                common_parent = Some(parent);
                break;
            }
            frame = parent;
            if frame == source {
                return Ok(zero_if_max(common));
            }
            depth += 1;
            if depth > MAX_GRAPH_DEPTH {
                return Err(LookupFailure::Loop);
            }
        }
        let Some(common_parent) = common_parent else {
            return Err(LookupFailure::NoPath);
        };
        for &(stamp, parent) in &chain {
            if stamp != 0 {
                common = common.min(stamp);
            }
            if parent == common_parent {
                break;
            }
        }
        Ok(zero_if_max(common))
    }
}

/// `TimeCache::findClosest` followed by `getData`'s choice of parent.
fn find_closest(samples: &VecDeque<(i64, u32)>, time_ns: i64) -> Result<u32, Extrapolation> {
    let (Some(&(earliest, earliest_parent)), Some(&(latest, latest_parent))) =
        (samples.front(), samples.back())
    else {
        return Err(Extrapolation::OnlyTime);
    };
    if time_ns == 0 {
        return Ok(latest_parent);
    }
    if samples.len() == 1 {
        return if latest == time_ns {
            Ok(latest_parent)
        } else {
            Err(Extrapolation::OnlyTime)
        };
    }
    if time_ns == latest {
        return Ok(latest_parent);
    }
    if time_ns == earliest {
        return Ok(earliest_parent);
    }
    if time_ns > latest {
        return Err(Extrapolation::Future);
    }
    if time_ns < earliest {
        return Err(Extrapolation::Past);
    }
    // The older of the two samples around the time (or the one at it) names the parent:
    // `interpolate` keeps its frame, and getData takes it when the two parents differ.
    let older = samples.partition_point(|&(s, _)| s <= time_ns);
    samples
        .get(older.saturating_sub(1))
        .map(|&(_, parent)| parent)
        .ok_or(Extrapolation::OnlyTime)
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: i64 = 1_000_000_000;

    #[test]
    fn pruning_in_batches_then_exactly_holds_what_tf2_holds() {
        // Stamps mostly in order, some late, some repeated, some far too old, on three
        // frames at different rates: after every insert the batch-pruned buffer, pruned
        // exactly, equals the buffer that prunes on every insert, and both refuse alike.
        let cache_ns = 2 * S;
        let mut exact = Tf2Buffer::new(cache_ns);
        let mut batched = Tf2Buffer::new(cache_ns).pruning_in_batches();
        let mut seed: u64 = 7;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            seed >> 33
        };
        for i in 0..5000_i64 {
            let frame = 1 + (i % 3) as u32;
            let jitter = match next() % 10 {
                0 => -(3 * S),                             // older than the cache: refused
                1 => -((next() % 500) as i64) * 1_000_000, // late, inside the cache
                2 => 0,                                    // maybe repeated
                _ => (next() % 3) as i64 * 1_000_000,
            };
            let stamp = i * 10_000_000 / (frame as i64) + jitter;
            let a = exact.insert(frame, 0, stamp, false);
            let b = batched.insert(frame, 0, stamp, false);
            assert_eq!(a, b, "insert {i}: stamp {stamp} on frame {frame}");
            if i % 97 == 0 {
                assert_eq!(batched.pruned_exactly(), exact, "after insert {i}");
            }
        }
        assert_eq!(batched.pruned_exactly(), exact);
        // Batches keep more than tf2 would, and never more than one cache length more.
        assert_ne!(batched, exact);
    }
    // Frames: 0 map, 1 odom, 2 base_link, 3 camera, 4 other tree's root, 5 its child.
    const MAP: u32 = 0;
    const ODOM: u32 = 1;
    const BASE: u32 = 2;
    const CAMERA: u32 = 3;
    const ROOT2: u32 = 4;
    const CHILD2: u32 = 5;

    fn answer(buffer: &Tf2Buffer, target: u32, source: u32, t: i64) -> Result<(), LookupFailure> {
        buffer.lookup(target, source, t, &mut Vec::new())
    }

    #[test]
    fn a_dynamic_cache_answers_between_its_oldest_and_newest_stamps() {
        let mut b = Tf2Buffer::new(10 * S);
        b.insert(ODOM, MAP, 10 * S, false);
        // One sample answers only its own stamp.
        assert_eq!(answer(&b, MAP, ODOM, 10 * S), Ok(()));
        assert_eq!(
            answer(&b, MAP, ODOM, 11 * S),
            Err(LookupFailure::Extrapolation(Extrapolation::OnlyTime))
        );
        b.insert(ODOM, MAP, 12 * S, false);
        assert_eq!(answer(&b, MAP, ODOM, 11 * S), Ok(()));
        assert_eq!(answer(&b, ODOM, MAP, 12 * S), Ok(()));
        assert_eq!(
            answer(&b, MAP, ODOM, 12 * S + 1),
            Err(LookupFailure::Extrapolation(Extrapolation::Future))
        );
        assert_eq!(
            answer(&b, MAP, ODOM, 10 * S - 1),
            Err(LookupFailure::Extrapolation(Extrapolation::Past))
        );
        // Time 0 is the newest sample.
        assert_eq!(answer(&b, MAP, ODOM, 0), Ok(()));
    }

    #[test]
    fn old_samples_are_refused_and_pruned_at_the_cache_length() {
        let mut b = Tf2Buffer::new(10 * S);
        assert!(b.insert(ODOM, MAP, 20 * S, false));
        // Exactly the cache length older is kept (tf2 compares strictly).
        assert!(b.insert(ODOM, MAP, 10 * S, false));
        assert!(!b.insert(ODOM, MAP, 10 * S - 1, false), "TF_OLD_DATA");
        assert!(!b.insert(ODOM, MAP, 20 * S, false), "TF_REPEATED_DATA");
        assert_eq!(answer(&b, MAP, ODOM, 10 * S), Ok(()));
        // A newer sample prunes the one now more than 10 s older.
        assert!(b.insert(ODOM, MAP, 20 * S + 1, false));
        assert_eq!(
            answer(&b, MAP, ODOM, 10 * S),
            Err(LookupFailure::Extrapolation(Extrapolation::Past))
        );
        assert!(b.never_again(ODOM, 10 * S));
        assert!(!b.never_again(ODOM, 11 * S));
    }

    #[test]
    fn static_edges_answer_any_time_and_two_trees_have_no_path() {
        let mut b = Tf2Buffer::new(10 * S);
        b.insert(CAMERA, BASE, 5 * S, true);
        assert_eq!(answer(&b, BASE, CAMERA, 1), Ok(()));
        assert_eq!(answer(&b, CAMERA, BASE, 99 * S), Ok(()));
        b.insert(CHILD2, ROOT2, 5 * S, true);
        assert_eq!(answer(&b, BASE, CHILD2, S), Err(LookupFailure::NoPath));
        // A dynamic edge that cannot answer, on the source's side, is reported instead
        // of the missing connection.
        b.insert(BASE, ODOM, 5 * S, false);
        b.insert(BASE, ODOM, 6 * S, false);
        assert_eq!(
            answer(&b, ROOT2, CAMERA, 7 * S),
            Err(LookupFailure::Extrapolation(Extrapolation::Future))
        );
        assert_eq!(
            answer(&b, ROOT2, CAMERA, 5 * S + 1),
            Err(LookupFailure::NoPath)
        );
    }

    #[test]
    fn the_target_side_error_comes_before_the_source_side_error() {
        let mut b = Tf2Buffer::new(10 * S);
        b.insert(ODOM, MAP, 5 * S, false);
        b.insert(ODOM, MAP, 6 * S, false);
        b.insert(BASE, ODOM, S, false);
        b.insert(BASE, ODOM, 2 * S, false);
        b.insert(CAMERA, MAP, 3 * S, false);
        b.insert(CAMERA, MAP, 4 * S, false);
        b.insert(CHILD2, MAP, S, true);
        // Source base_link fails into the future at 4.5 s; the static target answers, so
        // the walk from it reaches map, not base_link: the source's error is reported.
        assert_eq!(
            answer(&b, CHILD2, BASE, 4 * S + S / 2),
            Err(LookupFailure::Extrapolation(Extrapolation::Future))
        );
        // At 1.5 s base_link answers, odom fails into the past: top is odom; the target
        // camera fails into the past first.
        let mut reads = Vec::new();
        assert_eq!(
            b.lookup(CAMERA, BASE, S + S / 2, &mut reads),
            Err(LookupFailure::Extrapolation(Extrapolation::Past))
        );
        assert_eq!(
            reads,
            vec![
                (BASE, Read::Parent(ODOM)),
                (ODOM, Read::Failed),
                (CAMERA, Read::Failed)
            ]
        );
    }

    #[test]
    fn a_target_below_a_failing_edge_is_reached_without_it() {
        let mut b = Tf2Buffer::new(10 * S);
        b.insert(ODOM, MAP, 5 * S, false); // one sample: fails at other times
        b.insert(BASE, ODOM, S, true);
        b.insert(CAMERA, ODOM, S, true);
        assert_eq!(answer(&b, CAMERA, BASE, 3 * S), Ok(()));
        assert_eq!(
            answer(&b, MAP, BASE, 3 * S),
            Err(LookupFailure::Extrapolation(Extrapolation::OnlyTime))
        );
    }

    #[test]
    fn the_parent_is_the_older_samples_parent_when_a_frame_is_reparented() {
        let mut b = Tf2Buffer::new(10 * S);
        b.insert(BASE, ODOM, S, false);
        b.insert(BASE, MAP, 2 * S, false);
        b.insert(ODOM, MAP, S, true);
        let mut reads = Vec::new();
        assert_eq!(b.lookup(MAP, BASE, S + S / 2, &mut reads), Ok(()));
        assert_eq!(reads.first(), Some(&(BASE, Read::Parent(ODOM))));
        reads.clear();
        assert_eq!(b.lookup(MAP, BASE, 2 * S, &mut reads), Ok(()));
        assert_eq!(reads.first(), Some(&(BASE, Read::Parent(MAP))));
    }

    #[test]
    fn a_loop_is_a_lookup_error() {
        let mut b = Tf2Buffer::new(10 * S);
        b.insert(ODOM, BASE, S, true);
        b.insert(BASE, ODOM, S, true);
        assert_eq!(answer(&b, MAP, BASE, S), Err(LookupFailure::Loop));
    }

    #[test]
    fn time_zero_uses_the_latest_common_time() {
        let mut b = Tf2Buffer::new(10 * S);
        b.insert(ODOM, MAP, 5 * S, false);
        b.insert(ODOM, MAP, 9 * S, false);
        b.insert(BASE, ODOM, 2 * S, false);
        b.insert(BASE, ODOM, 7 * S, false);
        b.insert(CAMERA, BASE, S, true);
        // The common time is 7 s, which both caches answer.
        assert_eq!(answer(&b, MAP, CAMERA, 0), Ok(()));
        b.insert(CHILD2, ROOT2, S, true);
        assert_eq!(answer(&b, ROOT2, CAMERA, 0), Err(LookupFailure::NoPath));
    }
}
