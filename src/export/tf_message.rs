//! `tf2_msgs/msg/TFMessage` as a ROS 2 bag holds it: the `ros2msg` schema text, the CDR
//! bytes (little-endian), and rosbag2's QoS metadata for `/tf` and `/tf_static`.

use crate::evidence::SampleEvidence;

/// The schema's name, as rosbag2 writes it.
pub(super) const SCHEMA_NAME: &str = "tf2_msgs/msg/TFMessage";

/// The message definition with its dependencies, in the `ros2msg` encoding rosbag2 and
/// `ros2 bag record` write (each dependency after a line of 80 `=` and `MSG: name`).
pub(super) const SCHEMA_TEXT: &str = "geometry_msgs/TransformStamped[] transforms
================================================================================
MSG: geometry_msgs/TransformStamped
std_msgs/Header header
string child_frame_id
geometry_msgs/Transform transform
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: geometry_msgs/Transform
geometry_msgs/Vector3 translation
geometry_msgs/Quaternion rotation
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
";

/// rosbag2's `offered_qos_profiles` of a channel (the YAML `ros2 bag record` writes): what
/// `ros2 bag play` offers when it replays the topic. `/tf_static` is reliable,
/// transient-local, keep-last 1, as tf2's static broadcaster offers it, so a listener that
/// starts late still gets the statics; `/tf` reliable and volatile, keep-last 100.
pub(super) fn offered_qos_profiles(is_static: bool) -> String {
    // rmw enums: history 1 keep-last; reliability 1 reliable; durability 1 transient
    // local, 2 volatile; liveliness 1 automatic. The durations are rmw's "infinite".
    let (depth, durability) = if is_static { (1, 1) } else { (100, 2) };
    let infinite = "\n    sec: 2147483647\n    nsec: 4294967295";
    format!(
        "- history: 1\n  depth: {depth}\n  reliability: 1\n  durability: {durability}\n  \
         deadline:{infinite}\n  lifespan:{infinite}\n  liveliness: 1\n  \
         liveliness_lease_duration:{infinite}\n  avoid_ros_namespace_conventions: false\n"
    )
}

/// One transform of a message: `parent_from_child` at its stamp.
pub(super) struct Stamped<'a> {
    pub parent: &'a str,
    pub child: &'a str,
    pub sample: SampleEvidence,
}

/// Plain CDR, little-endian: alignment counts from the start of the body, after the
/// 4-byte encapsulation header.
struct Cdr {
    bytes: Vec<u8>,
}

impl Cdr {
    fn new() -> Cdr {
        Cdr {
            bytes: vec![0x00, 0x01, 0x00, 0x00],
        }
    }

    fn align(&mut self, n: usize) {
        while !(self.bytes.len() - 4).is_multiple_of(n) {
            self.bytes.push(0);
        }
    }

    fn u32(&mut self, v: u32) {
        self.align(4);
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }

    fn i32(&mut self, v: i32) {
        self.align(4);
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }

    fn f64(&mut self, v: f64) {
        self.align(8);
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }

    /// A string: its length counting the NUL, the bytes, the NUL.
    fn string(&mut self, s: &str) {
        self.u32(u32::try_from(s.len() + 1).unwrap_or(u32::MAX));
        self.bytes.extend_from_slice(s.as_bytes());
        self.bytes.push(0);
    }
}

/// The CDR bytes of a `TFMessage` holding `transforms`. The case has checked every stamp
/// is within ROS time (`int32` seconds, not negative).
pub(super) fn encode(transforms: &[Stamped<'_>]) -> Vec<u8> {
    let mut cdr = Cdr::new();
    cdr.u32(u32::try_from(transforms.len()).unwrap_or(u32::MAX));
    for t in transforms {
        let ns = t.sample.stamp_ns;
        cdr.i32(i32::try_from(ns.div_euclid(1_000_000_000)).unwrap_or(i32::MAX));
        cdr.u32(u32::try_from(ns.rem_euclid(1_000_000_000)).unwrap_or(0));
        cdr.string(t.parent);
        cdr.string(t.child);
        for v in t.sample.pose.translation_m {
            cdr.f64(v);
        }
        for v in t.sample.pose.quat_xyzw {
            cdr.f64(v);
        }
    }
    cdr.bytes
}
