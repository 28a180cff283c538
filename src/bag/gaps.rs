//! A fixed-size log-scale histogram of the gaps between samples of one edge, so the median
//! gap and the stall count need memory per edge, not per sample.

/// Bins grow by 2%: the median is known to within 1%.
const BIN_RATIO_LN: f64 = 0.019_802_627_296_179_712; // ln(1.02)
/// Gaps below 1 microsecond share bin 0.
const SMALLEST_GAP_NS: f64 = 1_000.0;
/// Enough bins for gaps up to about 10^13 ns (2.8 hours); longer gaps share the last bin.
const BINS: usize = 1_200;

/// Histogram of gaps in nanoseconds.
#[derive(Debug, Clone)]
pub(crate) struct GapHistogram {
    counts: Box<[u32; BINS]>,
    /// Sum of the gaps in each bin, so the median is the mean of its bin (exact when the
    /// gaps there are all equal, as a steady publisher's are).
    sums_ns: Box<[u64; BINS]>,
    total: u64,
}

impl Default for GapHistogram {
    fn default() -> Self {
        GapHistogram {
            counts: Box::new([0; BINS]),
            sums_ns: Box::new([0; BINS]),
            total: 0,
        }
    }
}

fn bin_of(gap_ns: i64) -> usize {
    let gap = gap_ns as f64;
    if gap < SMALLEST_GAP_NS {
        return 0;
    }
    let bin = ((gap / SMALLEST_GAP_NS).ln() / BIN_RATIO_LN) as usize + 1;
    bin.min(BINS - 1)
}

/// The geometric middle of a bin, in nanoseconds.
fn bin_center_ns(bin: usize) -> f64 {
    if bin == 0 {
        return 0.0;
    }
    SMALLEST_GAP_NS * ((bin as f64 - 0.5) * BIN_RATIO_LN).exp()
}

impl GapHistogram {
    pub(crate) fn add(&mut self, gap_ns: i64) {
        let bin = bin_of(gap_ns);
        if let (Some(count), Some(sum)) = (self.counts.get_mut(bin), self.sums_ns.get_mut(bin)) {
            *count = count.saturating_add(1);
            *sum = sum.saturating_add(gap_ns.max(0) as u64);
        }
        self.total += 1;
    }

    /// The median gap in nanoseconds (within 1%), or `None` with no gap yet.
    pub(crate) fn median_ns(&self) -> Option<f64> {
        if self.total == 0 {
            return None;
        }
        let half = self.total.div_ceil(2);
        let mut seen = 0u64;
        for (bin, &count) in self.counts.iter().enumerate() {
            seen += u64::from(count);
            if seen >= half {
                let sum = self.sums_ns.get(bin).copied().unwrap_or(0);
                return Some(if count > 0 && sum < u64::MAX {
                    sum as f64 / f64::from(count)
                } else {
                    bin_center_ns(bin)
                });
            }
        }
        None
    }

    /// How many gaps are longer than `threshold_ns` (counted by whole bins above the bin
    /// that holds the threshold, so within 2%).
    pub(crate) fn count_above(&self, threshold_ns: f64) -> u64 {
        let first = bin_of(threshold_ns.min(i64::MAX as f64) as i64) + 1;
        self.counts.iter().skip(first).map(|&c| u64::from(c)).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_a_steady_100_hz_edge_is_10_ms() {
        let mut h = GapHistogram::default();
        for _ in 0..1000 {
            h.add(10_000_000);
        }
        h.add(2_000_000_000);
        let median = h.median_ns().unwrap();
        assert_eq!(median, 1e7);
        assert_eq!(h.count_above(median * 10.0), 1);
        assert_eq!(h.count_above(5e9), 0);
    }

    #[test]
    fn zero_and_huge_gaps_are_binned() {
        let mut h = GapHistogram::default();
        h.add(0);
        h.add(i64::MAX);
        h.add(-5);
        assert_eq!(h.median_ns(), Some(0.0));
    }
}
