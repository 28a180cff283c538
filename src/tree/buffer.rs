//! One edge's samples: sorted by stamp in contiguous storage, found by binary search,
//! bounded by a time window (the newest sample defines it) and an optional count.

use super::Pose;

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

/// One stored sample: its stamp and pose in one 64-byte cache line, so a lookup that has
/// found the stamp already holds the pose.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct Sample {
    pub(crate) stamp_ns: i64,
    pub(crate) pose: Pose,
}

#[derive(Debug, Clone, Default)]
pub(crate) struct EdgeBuffer {
    samples: Vec<Sample>,
    // Samples before `start` were pruned; they are compacted away in bulk.
    start: usize,
    // (live samples - 1) / (newest - oldest) as a 0.64 fixed-point fraction: where the
    // search guesses a time falls, `(since_oldest * rate) >> 64`, one integer multiply.
    // Kept up to date on insert so a lookup needs no division or float conversion to make
    // the guess. Saturates at one sample per nanosecond (the guess is then low, and the
    // search falls back to bisection: the guess only decides where to look first).
    samples_per_ns_q64: u64,
    // The oldest live stamp when the rate was last computed (the guess counts from it);
    // kept here so the guess needs no load from the samples.
    guess_origin_ns: i64,
    // The most recent gap between consecutive samples and its reciprocal: publishers at a
    // fixed rate repeat it, and the interpolation factor then needs no division. Unsigned:
    // the gap between stamps near both ends of i64 does not fit in i64.
    common_gap_ns: u64,
    inverse_common_gap: f64,
}

impl EdgeBuffer {
    #[inline]
    pub(crate) fn samples(&self) -> &[Sample] {
        &self.samples[self.start..]
    }

    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.samples.len() - self.start
    }

    #[inline]
    pub(crate) fn oldest_ns(&self) -> Option<i64> {
        self.samples().first().map(|s| s.stamp_ns)
    }

    #[inline]
    pub(crate) fn newest_ns(&self) -> Option<i64> {
        self.samples().last().map(|s| s.stamp_ns)
    }

    pub(crate) fn clear(&mut self) {
        self.samples.clear();
        self.start = 0;
        self.samples_per_ns_q64 = 0;
    }

    fn refresh_rate(&mut self) {
        let live = &self.samples[self.start..];
        self.guess_origin_ns = live.first().map_or(0, |s| s.stamp_ns);
        self.samples_per_ns_q64 = match (live.first(), live.last()) {
            (Some(first), Some(last)) if last.stamp_ns > first.stamp_ns => {
                // 2^64 (len - 1) / span; `as` saturates at u64::MAX.
                ((live.len() - 1) as f64 / last.stamp_ns.abs_diff(first.stamp_ns) as f64
                    * 18_446_744_073_709_551_616.0) as u64
            }
            _ => 0,
        };
    }

    /// Replaces everything with one sample (a static edge holds one value).
    pub(crate) fn set_only(&mut self, stamp_ns: i64, pose: Pose) {
        self.clear();
        self.samples.push(Sample { stamp_ns, pose });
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
        let sample = Sample { stamp_ns, pose };
        match self.newest_ns() {
            None => self.samples.push(sample),
            Some(newest_ns) if stamp_ns > newest_ns => {
                let gap_ns = stamp_ns.abs_diff(newest_ns);
                if gap_ns != self.common_gap_ns {
                    self.common_gap_ns = gap_ns;
                    self.inverse_common_gap = 1.0 / gap_ns as f64;
                }
                self.samples.push(sample);
            }
            Some(newest_ns) => {
                if stamp_ns < newest_ns.saturating_sub(window_ns) {
                    return Err(Refusal::OutsideWindow { newest_ns });
                }
                let live = self.samples();
                let at = live.partition_point(|s| s.stamp_ns < stamp_ns);
                if let Some(existing) = live.get(at).filter(|s| s.stamp_ns == stamp_ns) {
                    return Err(Refusal::Repeated {
                        kept: existing.pose,
                    });
                }
                self.samples.insert(self.start + at, sample);
            }
        }
        self.prune(window_ns, cap);
        self.refresh_rate();
        Ok(())
    }

    fn prune(&mut self, window_ns: i64, cap: usize) {
        let live = self.samples();
        let (Some(oldest), Some(newest)) = (live.first(), live.last()) else {
            return;
        };
        let oldest_kept_ns = newest.stamp_ns.saturating_sub(window_ns);
        if oldest.stamp_ns >= oldest_kept_ns && live.len() <= cap {
            return; // the common case: nothing to prune
        }
        // tf2 keeps a sample exactly one window older than the newest.
        let drop = live
            .partition_point(|s| s.stamp_ns < oldest_kept_ns)
            .max(live.len().saturating_sub(cap));
        self.start += drop;
        if self.start > 64 && self.start * 2 > self.samples.len() {
            self.samples.drain(..self.start);
            self.start = 0;
        }
    }

    /// The newest sample (a static edge's only one).
    #[inline]
    pub(crate) fn newest(&self) -> Result<(Pose, Bracket), Miss> {
        let samples = self.samples();
        match samples.last() {
            Some(last) => Ok((last.pose, Bracket::Exact(samples.len() - 1))),
            None => Err(Miss::Empty),
        }
    }

    /// The newest sample's pose, as [`EdgeBuffer::newest`] without the bracket.
    #[inline(always)]
    pub(crate) fn newest_pose(&self) -> Option<Pose> {
        self.samples().last().map(|s| s.pose)
    }

    /// The pose at `t_ns`, as [`EdgeBuffer::sample_at`] without the bracket: `None` where
    /// that is an error. The common case (two samples around the guess) is decided here,
    /// inline; any other goes through the full search.
    #[inline(always)]
    pub(crate) fn pose_at(&self, t_ns: i64) -> Option<Pose> {
        let samples = self.samples();
        if samples.len() >= 2 {
            let guess = self.guess(t_ns).min(samples.len() - 2);
            if let [a, b, ..] = &samples[guess..]
                && a.stamp_ns <= t_ns
                && t_ns < b.stamp_ns
            {
                return Some(if a.stamp_ns == t_ns {
                    a.pose
                } else {
                    a.pose.interpolate(&b.pose, self.factor(a, b, t_ns))
                });
            }
        }
        self.pose_searched(t_ns)
    }

    #[inline(never)]
    fn pose_searched(&self, t_ns: i64) -> Option<Pose> {
        self.sample_at(t_ns).ok().map(|(pose, _)| pose)
    }

    /// Where the stamps' rate puts `t_ns`: an index into the live samples, maybe past them
    /// (a time before the oldest sample wraps to a large guess; it is only a guess).
    #[inline(always)]
    fn guess(&self, t_ns: i64) -> usize {
        let since_origin = t_ns.wrapping_sub(self.guess_origin_ns) as u64;
        ((u128::from(since_origin) * u128::from(self.samples_per_ns_q64)) >> 64) as usize
    }

    /// The interpolation factor of `t_ns` from `a` to `b`, for `a.stamp_ns < t_ns <
    /// b.stamp_ns`.
    #[inline(always)]
    fn factor(&self, a: &Sample, b: &Sample, t_ns: i64) -> f64 {
        let gap_ns = b.stamp_ns.abs_diff(a.stamp_ns);
        let since_ns = nanos_between(a.stamp_ns, t_ns);
        if gap_ns == self.common_gap_ns {
            since_ns * self.inverse_common_gap
        } else {
            since_ns / gap_ns as f64
        }
    }

    /// The pose at `t_ns` and the samples it came from. Inlined into the walk, so a lookup
    /// that reports no hops never builds the bracket.
    #[inline(always)]
    pub(crate) fn sample_at(&self, t_ns: i64) -> Result<(Pose, Bracket), Miss> {
        let bracket = self.bracket(t_ns)?;
        let samples = self.samples();
        let pose = match bracket {
            Bracket::Exact(i) => samples[i].pose,
            Bracket::Between(i, j, factor) => samples[i].pose.interpolate(&samples[j].pose, factor),
        };
        Ok((pose, bracket))
    }

    /// Where `t_ns` falls. One sample answers only at its own stamp.
    ///
    /// Samples usually arrive at a steady rate, so the search starts where linear
    /// interpolation of the stamps puts `t_ns`, looks at a few neighbours, and only then
    /// falls back to binary search: one or two cache lines instead of ten dependent loads.
    #[inline(always)]
    pub(crate) fn bracket(&self, t_ns: i64) -> Result<Bracket, Miss> {
        let samples = self.samples();
        // The common case first: two or more samples and `t` between the two at the guess.
        // Any other case (an end, a miss, a guess that is off) is decided by the full
        // search below, so this only decides how soon the same answer is found.
        if samples.len() >= 2 {
            let guess = self.guess(t_ns).min(samples.len() - 2);
            if let [a, b, ..] = &samples[guess..]
                && a.stamp_ns <= t_ns
                && t_ns < b.stamp_ns
            {
                return Ok(self.between(guess, a, b, t_ns));
            }
        }
        self.searched_bracket(t_ns)
    }

    /// `t_ns` at `samples[earlier]` (`a`) or between it and `samples[earlier + 1]` (`b`),
    /// for `a.stamp_ns <= t_ns < b.stamp_ns`.
    #[inline(always)]
    fn between(&self, earlier: usize, a: &Sample, b: &Sample, t_ns: i64) -> Bracket {
        if a.stamp_ns == t_ns {
            return Bracket::Exact(earlier);
        }
        Bracket::Between(earlier, earlier + 1, self.factor(a, b, t_ns))
    }

    /// [`EdgeBuffer::bracket`] by the full search: the ends, the guess and its neighbours,
    /// then bisection.
    #[inline(never)]
    fn searched_bracket(&self, t_ns: i64) -> Result<Bracket, Miss> {
        let samples = self.samples();
        let (Some(oldest), Some(newest)) = (samples.first(), samples.last()) else {
            return Err(Miss::Empty);
        };
        let (oldest, newest) = (oldest.stamp_ns, newest.stamp_ns);
        if t_ns >= newest {
            return if t_ns == newest {
                Ok(Bracket::Exact(samples.len() - 1))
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
        // oldest < t < newest: at least two samples. Find `earlier` with
        // stamps[earlier] <= t < stamps[earlier + 1]: first at the guess and its
        // neighbours (jittered stamps land one off), then by binary search.
        let last = samples.len() - 1;
        let guess = self.guess(t_ns).min(last - 1);
        let earlier = match samples[guess..] {
            [ref a, ref b, ..] if a.stamp_ns <= t_ns && t_ns < b.stamp_ns => guess,
            // The guess is low: t is at or past its later sample.
            [_, ref b, ref c, ..] if b.stamp_ns <= t_ns && t_ns < c.stamp_ns => guess + 1,
            _ => match guess.checked_sub(1).map(|g| &samples[g..]) {
                Some([a, b, ..]) if a.stamp_ns <= t_ns && t_ns < b.stamp_ns => guess - 1,
                _ => samples.partition_point(|s| s.stamp_ns <= t_ns) - 1,
            },
        };
        Ok(self.between(earlier, &samples[earlier], &samples[earlier + 1], t_ns))
    }
}

/// `later - earlier` as f64 for `earlier <= later`: the signed difference when it fits
/// (one conversion instruction), the unsigned one near the ends of i64.
#[inline(always)]
fn nanos_between(earlier: i64, later: i64) -> f64 {
    match later.checked_sub(earlier) {
        Some(ns) => ns as f64,
        None => later.abs_diff(earlier) as f64,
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
        assert_eq!(
            b.samples().iter().map(|s| s.stamp_ns).collect::<Vec<_>>(),
            [10, 20, 30, 40]
        );
        let refused = b.insert(20, pose(99.0), WINDOW, usize::MAX).unwrap_err();
        assert_eq!(refused, Refusal::Repeated { kept: pose(20.0) });
        assert_eq!(b.sample_at(20).unwrap().0, pose(20.0));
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
        assert_eq!(b.sample_at(175).unwrap().0, pose(0.75));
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
    fn the_search_finds_every_bracket_on_uneven_stamps() {
        let mut b = EdgeBuffer::default();
        // Uneven spacing defeats the interpolated guess; the fallback must still be exact.
        let stamps: Vec<i64> = (0..200).map(|k| k * k * k).collect();
        for &t in &stamps {
            b.insert(t, pose(t as f64), i64::MAX, usize::MAX).unwrap();
        }
        for t in 1..stamps[199] {
            if t % 997 != 0 && t != stamps[199] - 1 {
                continue;
            }
            let later = stamps.partition_point(|&s| s <= t);
            let expected = if stamps[later - 1] == t {
                Bracket::Exact(later - 1)
            } else {
                let f = (t - stamps[later - 1]) as f64 / (stamps[later] - stamps[later - 1]) as f64;
                Bracket::Between(later - 1, later, f)
            };
            // The factor may come from a cached reciprocal: equal to within an ulp or two.
            match (b.bracket(t), expected) {
                (Ok(Bracket::Between(i, j, f)), Bracket::Between(ei, ej, ef)) => {
                    assert_eq!((i, j), (ei, ej), "t = {t}");
                    assert!((f - ef).abs() <= 4.0 * f64::EPSILON, "t = {t}: {f} vs {ef}");
                }
                (found, expected) => assert_eq!(found, Ok(expected), "t = {t}"),
            }
        }
    }

    #[test]
    fn the_pose_without_its_bracket_is_the_same_pose() {
        // Steady, jittered and uneven stamps, and times at, between, before and after
        // them: `pose_at` (the guess first) answers exactly as `sample_at`, to the bit.
        let rotation = |k: i64| {
            let half = 0.001 * k as f64;
            [0.0, half.sin(), 0.0, half.cos()]
        };
        let stamp_sets: [Vec<i64>; 3] = [
            (0..300).map(|k| 1_000 + 10 * k).collect(),
            (0..300).map(|k| 1_000 + 10 * k + (k * 7919) % 5).collect(),
            (0..300).map(|k| k * k * k).collect(),
        ];
        for stamps in &stamp_sets {
            let mut b = EdgeBuffer::default();
            for (k, &t) in stamps.iter().enumerate() {
                let pose = Pose {
                    rotation_xyzw: rotation(k as i64),
                    translation_m: [t as f64, 0.5, -0.25],
                };
                b.insert(t, pose, i64::MAX, usize::MAX).unwrap();
            }
            let (first, last) = (stamps[0], stamps[stamps.len() - 1]);
            let step = ((last - first) / 5_000).max(1);
            let mut times: Vec<i64> = (first - 3..=last + 3).step_by(step as usize).collect();
            times.extend(stamps.iter().flat_map(|&t| [t - 1, t, t + 1]));
            for t in times {
                let expected = b.sample_at(t).ok().map(|(pose, _)| pose);
                assert_eq!(b.pose_at(t), expected, "t = {t}");
            }
        }
        assert_eq!(EdgeBuffer::default().pose_at(0), None);
    }

    #[test]
    fn the_cap_bounds_the_count_and_compaction_keeps_order() {
        let mut b = EdgeBuffer::default();
        for t in 0..1000 {
            b.insert(t, pose(t as f64), i64::MAX, 100).unwrap();
        }
        assert_eq!(b.len(), 100);
        assert_eq!(b.oldest_ns(), Some(900));
        assert!(b.samples.len() < 300, "compaction keeps storage bounded");
        assert_eq!(b.sample_at(950).unwrap().0, pose(950.0));
    }
}
