//! One edge's samples: sorted by stamp in contiguous storage, found by binary search,
//! bounded by a time window (the newest sample defines it) and an optional count.

use super::pose::Pose;

/// Where a query time falls among an edge's samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Bracket {
    /// A sample has exactly this stamp.
    Exact(usize),
    /// Between two samples; `factor` in (0, 1) from the earlier to the later.
    Between(usize, usize, f64),
}

/// Why no bracket exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Miss {
    Empty,
    /// Before the oldest sample.
    Past,
    /// After the newest sample.
    Future,
}

/// Why a sample was not stored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Refusal {
    /// A sample with the same stamp is already stored (it stays).
    Repeated { kept: Pose },
    /// Older than the newest sample minus the window.
    OutsideWindow { newest_ns: i64 },
}

#[derive(Debug, Clone, Default)]
pub(crate) struct EdgeBuffer {
    // Parallel arrays: the binary search touches only the dense stamps.
    stamps_ns: Vec<i64>,
    poses: Vec<Pose>,
    // Samples before `start` were pruned; they are compacted away in bulk.
    start: usize,
}

impl EdgeBuffer {
    pub(crate) fn stamps_ns(&self) -> &[i64] {
        &self.stamps_ns[self.start..]
    }

    pub(crate) fn poses(&self) -> &[Pose] {
        &self.poses[self.start..]
    }

    pub(crate) fn len(&self) -> usize {
        self.stamps_ns.len() - self.start
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub(crate) fn oldest_ns(&self) -> Option<i64> {
        self.stamps_ns().first().copied()
    }

    pub(crate) fn newest_ns(&self) -> Option<i64> {
        self.stamps_ns.last().copied().filter(|_| !self.is_empty())
    }

    pub(crate) fn clear(&mut self) {
        self.stamps_ns.clear();
        self.poses.clear();
        self.start = 0;
    }

    /// Replaces everything with one sample (a static edge holds one value).
    pub(crate) fn set_only(&mut self, stamp_ns: i64, pose: Pose) {
        self.clear();
        self.stamps_ns.push(stamp_ns);
        self.poses.push(pose);
    }

    /// Stores a sample in stamp order; refuses a repeated stamp and data older than the
    /// window (both as tf2 does), then prunes to the window and the cap.
    pub(crate) fn insert(
        &mut self,
        stamp_ns: i64,
        pose: Pose,
        window_ns: i64,
        cap: usize,
    ) -> Result<(), Refusal> {
        match self.newest_ns() {
            None => {
                self.stamps_ns.push(stamp_ns);
                self.poses.push(pose);
            }
            Some(newest_ns) if stamp_ns > newest_ns => {
                self.stamps_ns.push(stamp_ns);
                self.poses.push(pose);
            }
            Some(newest_ns) => {
                if stamp_ns < newest_ns.saturating_sub(window_ns) {
                    return Err(Refusal::OutsideWindow { newest_ns });
                }
                let live = self.stamps_ns();
                let at = live.partition_point(|&s| s < stamp_ns);
                if live.get(at) == Some(&stamp_ns) {
                    return Err(Refusal::Repeated {
                        kept: self.poses()[at],
                    });
                }
                self.stamps_ns.insert(self.start + at, stamp_ns);
                self.poses.insert(self.start + at, pose);
            }
        }
        self.prune(window_ns, cap);
        Ok(())
    }

    fn prune(&mut self, window_ns: i64, cap: usize) {
        let Some(newest_ns) = self.newest_ns() else {
            return;
        };
        let oldest_kept_ns = newest_ns.saturating_sub(window_ns);
        let live = self.stamps_ns();
        // tf2 keeps a sample exactly one window older than the newest.
        let mut drop = live.partition_point(|&s| s < oldest_kept_ns);
        drop = drop.max(live.len().saturating_sub(cap));
        self.start += drop;
        if self.start > 64 && self.start * 2 > self.stamps_ns.len() {
            self.stamps_ns.drain(..self.start);
            self.poses.drain(..self.start);
            self.start = 0;
        }
    }

    /// Where `t_ns` falls. One sample answers only at its own stamp.
    #[inline]
    pub(crate) fn bracket(&self, t_ns: i64) -> Result<Bracket, Miss> {
        let stamps = self.stamps_ns();
        let (Some(&oldest), Some(&newest)) = (stamps.first(), stamps.last()) else {
            return Err(Miss::Empty);
        };
        if t_ns >= newest {
            return if t_ns == newest {
                Ok(Bracket::Exact(stamps.len() - 1))
            } else {
                Err(Miss::Future)
            };
        }
        if t_ns <= oldest {
            return if t_ns == oldest {
                Ok(Bracket::Exact(0))
            } else {
                Err(Miss::Past)
            };
        }
        // oldest < t < newest: at least two samples, and 0 < later < len.
        let later = stamps.partition_point(|&s| s <= t_ns);
        let earlier = later - 1;
        if stamps[earlier] == t_ns {
            return Ok(Bracket::Exact(earlier));
        }
        let factor = (t_ns - stamps[earlier]) as f64 / (stamps[later] - stamps[earlier]) as f64;
        Ok(Bracket::Between(earlier, later, factor))
    }

    /// The pose at a bracket.
    #[inline]
    pub(crate) fn pose_at(&self, bracket: Bracket) -> Pose {
        let poses = self.poses();
        match bracket {
            Bracket::Exact(i) => poses[i],
            Bracket::Between(i, j, factor) => poses[i].interpolate(&poses[j], factor),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f64) -> Pose {
        Pose {
            translation_m: [x, 0.0, 0.0],
            ..Pose::IDENTITY
        }
    }

    const WINDOW: i64 = 10_000;

    #[test]
    fn out_of_order_inserts_are_sorted_and_repeats_refused() {
        let mut b = EdgeBuffer::default();
        for t in [30, 10, 20, 40] {
            b.insert(t, pose(t as f64), WINDOW, usize::MAX).unwrap();
        }
        assert_eq!(b.stamps_ns(), &[10, 20, 30, 40]);
        let refused = b.insert(20, pose(99.0), WINDOW, usize::MAX).unwrap_err();
        assert_eq!(refused, Refusal::Repeated { kept: pose(20.0) });
        assert_eq!(b.pose_at(Bracket::Exact(1)), pose(20.0));
    }

    #[test]
    fn brackets_interpolate_and_refuse_extrapolation() {
        let mut b = EdgeBuffer::default();
        b.insert(100, pose(0.0), WINDOW, usize::MAX).unwrap();
        assert_eq!(b.bracket(100), Ok(Bracket::Exact(0)));
        assert_eq!(b.bracket(101), Err(Miss::Future));
        b.insert(200, pose(1.0), WINDOW, usize::MAX).unwrap();
        assert_eq!(b.bracket(150), Ok(Bracket::Between(0, 1, 0.5)));
        assert_eq!(b.bracket(99), Err(Miss::Past));
        assert_eq!(b.pose_at(b.bracket(175).unwrap()), pose(0.75));
        assert_eq!(EdgeBuffer::default().bracket(0), Err(Miss::Empty));
    }

    #[test]
    fn the_window_keeps_its_boundary_and_refuses_older_data() {
        let mut b = EdgeBuffer::default();
        b.insert(WINDOW, pose(0.0), WINDOW, usize::MAX).unwrap();
        b.insert(0, pose(0.0), WINDOW, usize::MAX).unwrap();
        assert_eq!(b.oldest_ns(), Some(0));
        assert_eq!(
            b.insert(-1, pose(0.0), WINDOW, usize::MAX),
            Err(Refusal::OutsideWindow { newest_ns: WINDOW })
        );
        b.insert(WINDOW + 1, pose(0.0), WINDOW, usize::MAX).unwrap();
        assert_eq!(b.oldest_ns(), Some(WINDOW));
    }

    #[test]
    fn the_cap_bounds_the_count_and_compaction_keeps_order() {
        let mut b = EdgeBuffer::default();
        for t in 0..1000 {
            b.insert(t, pose(t as f64), i64::MAX, 100).unwrap();
        }
        assert_eq!(b.len(), 100);
        assert_eq!(b.oldest_ns(), Some(900));
        assert!(b.stamps_ns.len() < 300, "compaction keeps storage bounded");
        assert_eq!(b.pose_at(b.bracket(950).unwrap()), pose(950.0));
    }
}
