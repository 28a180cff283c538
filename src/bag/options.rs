//! What the bag audit reads and the thresholds its checks use.

use crate::check::Tolerances;

/// Options of the bag audit. `Default` reads `/tf` and `/tf_static` with the thresholds
/// documented on each field.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct BagOptions {
    /// Topics of type `tf2_msgs/msg/TFMessage` to read besides `/tf` and `/tf_static`. A
    /// topic whose name ends in `tf_static` holds static edges.
    pub extra_topics: Vec<String>,
    /// The library's tolerances, used by the geometry checks (and `max_age_ns` for the
    /// delay, `clock_domain_gap_ns` for other-clock stamps).
    pub tolerances: Tolerances,
    /// `| |q| - 1 |` above which an accepted quaternion is not to be trusted (1e-6).
    pub untrusted_quaternion: f64,
    /// `| |q|^2 - 1 |` above which tf2 refuses a quaternion (0.01, tf2's own value).
    pub refused_quaternion: f64,
    /// A gap is a stall when it is longer than this many times the edge's median gap (10).
    pub stall_factor: f64,
    /// ... and longer than this, in nanoseconds (50 ms), so jitter on fast edges is not a
    /// stall.
    pub min_stall_ns: i64,
    /// How far a stamp may be ahead of its log time before it is a finding (1 ms: the
    /// recorder logs after the publisher stamps, so any lead is another clock or a bug).
    pub max_stamp_lead_ns: i64,
    /// A static edge first sent later than this after the bag's first message is late
    /// (1 s).
    pub static_late_ns: i64,
    /// Values of one static edge that differ by more than this (metres, or radians of
    /// rotation) are a change (1e-9).
    pub static_change: f64,
    /// The chain whose net delay to measure, `(source, target)`, as `tf2_monitor source
    /// target` (`None`: no chain). A chain the bag's tree does not have is an error.
    pub chain: Option<(String, String)>,
    /// Frames the sensor messages are looked up into (`--target-frame`); empty: the root
    /// of each message's frame in the tree at the end of the bag.
    pub target_frames: Vec<String>,
    /// tf2's cache length for the sensor audit, nanoseconds (10 s, `BufferCore`'s
    /// default; `--cache`).
    pub cache_ns: i64,
    /// How long after its arrival a sensor message may wait for its transform,
    /// nanoseconds (0: a lookup on arrival; `--wait`).
    pub wait_ns: i64,
    /// Topics read as sensor topics (their messages start with a `std_msgs/Header`)
    /// besides those the audit recognises from their schema or type name.
    pub sensor_topics: Vec<String>,
}

impl Default for BagOptions {
    fn default() -> Self {
        BagOptions {
            extra_topics: Vec::new(),
            tolerances: Tolerances::default(),
            untrusted_quaternion: 1e-6,
            refused_quaternion: 0.01,
            stall_factor: 10.0,
            min_stall_ns: 50_000_000,
            max_stamp_lead_ns: 1_000_000,
            static_late_ns: 1_000_000_000,
            static_change: 1e-9,
            chain: None,
            target_frames: Vec::new(),
            cache_ns: 10_000_000_000,
            wait_ns: 0,
            sensor_topics: Vec::new(),
        }
    }
}

impl BagOptions {
    /// Whether `topic` is read as a transform topic, and whether it holds static edges.
    pub(crate) fn transform_topic(&self, topic: &str) -> Option<bool> {
        let selected =
            topic == "/tf" || topic == "/tf_static" || self.extra_topics.iter().any(|t| t == topic);
        selected.then(|| topic.ends_with("tf_static"))
    }
}
