//! Per-edge state and statistics: counts, stamps, gaps, delays. Constant memory per edge.

use serde::{Deserialize, Serialize};

use super::authority_checks::PublisherTrack;
use super::gaps::GapHistogram;

/// At most this many long-gap candidates are kept per edge to time the stalls (the stall
/// count itself comes from the histogram, so it stays exact beyond this).
const MAX_GAP_CANDIDATES: usize = 4_096;

/// A long gap seen while streaming: its length and the log time it ended at.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GapCandidate {
    pub(crate) gap_ns: i64,
    pub(crate) end_log_ns: i64,
}

/// Running state of one edge (parent, child, static or not).
#[derive(Debug, Clone)]
pub(crate) struct EdgeState {
    pub(crate) parent: String,
    pub(crate) child: String,
    pub(crate) is_static: bool,
    /// The topic the edge was first seen on (its publisher, as far as a bag can tell).
    pub(crate) topic: String,
    pub(crate) count: u64,
    pub(crate) first_stamp_ns: i64,
    pub(crate) last_stamp_ns: i64,
    pub(crate) first_log_ns: i64,
    pub(crate) last_log_ns: i64,
    pub(crate) gaps: GapHistogram,
    pub(crate) max_gap_ns: i64,
    gap_ewma_ns: f64,
    pub(crate) gap_candidates: Vec<GapCandidate>,
    pub(crate) delay_sum_s: f64,
    pub(crate) delay_count: u64,
    pub(crate) delay_max_ns: i64,
    /// The first value of a static edge: translation (m) and normalised quaternion.
    pub(crate) static_value: Option<([f64; 3], [f64; 4])>,
    /// Whether every sample must go through the library's geometry checks (an optical
    /// frame pair, whose rotation is checked).
    pub(crate) geometry_every_sample: bool,
    /// The two-publishers rule's state (dynamic edges).
    pub(crate) publishers: PublisherTrack,
    /// The files of a bag directory a static edge was sent in, by number, ascending.
    pub(crate) files: Vec<u32>,
}

impl EdgeState {
    pub(crate) fn new(parent: &str, child: &str, is_static: bool, topic: &str) -> EdgeState {
        EdgeState {
            parent: parent.to_owned(),
            child: child.to_owned(),
            is_static,
            topic: topic.to_owned(),
            count: 0,
            first_stamp_ns: 0,
            last_stamp_ns: 0,
            first_log_ns: 0,
            last_log_ns: 0,
            gaps: GapHistogram::default(),
            max_gap_ns: 0,
            gap_ewma_ns: 0.0,
            gap_candidates: Vec::new(),
            delay_sum_s: 0.0,
            delay_count: 0,
            delay_max_ns: i64::MIN,
            static_value: None,
            geometry_every_sample: parent.contains("optical") || child.contains("optical"),
            publishers: PublisherTrack::default(),
            files: Vec::new(),
        }
    }

    /// Counts a sample and its log-time gap. Returns the previous stamp, if any.
    pub(crate) fn observe(&mut self, stamp_ns: i64, log_ns: i64) -> Option<i64> {
        self.count += 1;
        if self.count == 1 {
            self.first_stamp_ns = stamp_ns;
            self.last_stamp_ns = stamp_ns;
            self.first_log_ns = log_ns;
            self.last_log_ns = log_ns;
            return None;
        }
        let previous_stamp = self.last_stamp_ns;
        let gap_ns = log_ns.saturating_sub(self.last_log_ns).max(0);
        self.gaps.add(gap_ns);
        self.max_gap_ns = self.max_gap_ns.max(gap_ns);
        // Keep the gaps that stand out from the recent period; the final stall threshold
        // (a multiple of the median) is only known at the end.
        let gap = gap_ns as f64;
        if (self.count <= 3 || gap > 2.0 * self.gap_ewma_ns) && gap > 0.0 {
            let candidate = GapCandidate {
                gap_ns,
                end_log_ns: log_ns,
            };
            if self.gap_candidates.len() < MAX_GAP_CANDIDATES {
                self.gap_candidates.push(candidate);
            } else if let Some(last) = self.gap_candidates.last_mut() {
                *last = candidate;
            }
        }
        self.gap_ewma_ns = if self.count == 2 {
            gap
        } else {
            0.9 * self.gap_ewma_ns + 0.1 * gap
        };
        self.last_stamp_ns = stamp_ns;
        self.last_log_ns = self.last_log_ns.max(log_ns);
        Some(previous_stamp)
    }

    pub(crate) fn observe_delay(&mut self, delay_ns: i64) {
        self.delay_sum_s += delay_ns as f64 * 1e-9;
        self.delay_count += 1;
        self.delay_max_ns = self.delay_max_ns.max(delay_ns);
    }

    /// Publication rate over log time (`None` for static edges and single samples).
    pub(crate) fn rate_hz(&self) -> Option<f64> {
        let span_s = self.last_log_ns.saturating_sub(self.first_log_ns) as f64 * 1e-9;
        (!self.is_static && self.count >= 2 && span_s > 0.0)
            .then(|| (self.count - 1) as f64 / span_s)
    }

    pub(crate) fn median_gap_s(&self) -> Option<f64> {
        self.gaps.median_ns().map(|ns| ns * 1e-9)
    }

    pub(crate) fn report(&self) -> EdgeReport {
        let dynamic_with_gaps = !self.is_static && self.count >= 2;
        EdgeReport {
            parent: self.parent.clone(),
            child: self.child.clone(),
            is_static: self.is_static,
            count: self.count,
            rate_hz: self.rate_hz(),
            first_stamp_ns: self.first_stamp_ns,
            last_stamp_ns: self.last_stamp_ns,
            max_gap_s: dynamic_with_gaps.then_some(self.max_gap_ns as f64 * 1e-9),
            delay_mean_s: (self.delay_count > 0)
                .then(|| self.delay_sum_s / self.delay_count as f64),
            delay_max_s: (self.delay_count > 0).then_some(self.delay_max_ns as f64 * 1e-9),
            topic: self.topic.clone(),
            median_gap_s: if dynamic_with_gaps {
                self.median_gap_s()
            } else {
                None
            },
            first_log_time_ns: self.first_log_ns,
            last_log_time_ns: self.last_log_ns,
        }
    }
}

/// One edge of the bag's tree, as the JSON report gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EdgeReport {
    /// Parent frame, as published.
    pub parent: String,
    /// Child frame, as published.
    pub child: String,
    /// Whether it came on a static topic.
    #[serde(rename = "static")]
    pub is_static: bool,
    /// Samples accepted for this edge.
    pub count: u64,
    /// Publication rate over log time (`null` for static edges and single samples).
    pub rate_hz: Option<f64>,
    /// Stamp of the first sample, nanoseconds.
    pub first_stamp_ns: i64,
    /// Stamp of the last sample, nanoseconds.
    pub last_stamp_ns: i64,
    /// Longest log-time gap between two samples, seconds.
    pub max_gap_s: Option<f64>,
    /// Mean of log time minus stamp, seconds (as `tf2_monitor` reports it).
    pub delay_mean_s: Option<f64>,
    /// Largest log time minus stamp, seconds.
    pub delay_max_s: Option<f64>,
    /// The topic it was first published on.
    #[serde(skip)]
    pub topic: String,
    /// Median log-time gap, seconds.
    #[serde(skip)]
    pub median_gap_s: Option<f64>,
    /// Log time of the first sample.
    #[serde(skip)]
    pub first_log_time_ns: i64,
    /// Log time of the last sample.
    #[serde(skip)]
    pub last_log_time_ns: i64,
}
