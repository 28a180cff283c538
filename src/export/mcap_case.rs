//! The MCAP case: the exported lookups' edges as `/tf` and `/tf_static` messages
//! (`tf2_msgs/msg/TFMessage`, CDR little-endian, the `ros2msg` schema, rosbag2's channel
//! metadata), so `ros2 bag play case.mcap` replays the case into RViz or Foxglove and
//! `frame-audit bag` reads it back.
//!
//! Each dynamic sample is one `/tf` message logged at its stamp (a sample several lookups
//! share goes in once); the static edges are one `/tf_static` message logged at the start
//! of the file (the earliest dynamic stamp, or the statics' latest stamp when there is no
//! dynamic edge), with their recorded stamps in the headers. A static edge that the record
//! holds with a second value (a program that set it again) gets a further `/tf_static`
//! message, logged when the first lookup that used that value was evaluated. Chunks are
//! uncompressed: no C library is needed to write or read them.

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;

use crate::evidence::{HopSource, SampleEvidence};

use super::tf_message::{self, Stamped};
use super::{Case, ExportError};

/// What [`write_mcap`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct McapSummary {
    /// `/tf` messages, one per dynamic sample.
    pub tf_messages: usize,
    /// `/tf_static` messages (one, plus one per static edge that changed value).
    pub tf_static_messages: usize,
    /// Static transforms over all `/tf_static` messages.
    pub static_transforms: usize,
    /// The first and last log time, ns.
    pub log_time_range_ns: (u64, u64),
}

fn bits(s: &SampleEvidence) -> [u64; 8] {
    let q = s.pose.quat_xyzw;
    let t = s.pose.translation_m;
    [
        s.stamp_ns as u64,
        q[0].to_bits(),
        q[1].to_bits(),
        q[2].to_bits(),
        q[3].to_bits(),
        t[0].to_bits(),
        t[1].to_bits(),
        t[2].to_bits(),
    ]
}

/// A static value, and when the first lookup that used it was evaluated.
struct StaticValue<'a> {
    parent: &'a str,
    child: &'a str,
    sample: SampleEvidence,
    first_used_ns: i64,
}

/// The case's distinct samples: the statics in record order (by value), the dynamic
/// samples once per edge and stamp, in stamp order (ties in record order).
fn samples(case: &Case) -> (Vec<StaticValue<'_>>, Vec<Stamped<'_>>) {
    let mut statics: Vec<StaticValue<'_>> = Vec::new();
    let mut dynamic: BTreeMap<(i64, usize), Stamped<'_>> = BTreeMap::new();
    let mut seen: Vec<(&str, &str, i64)> = Vec::new();
    for exported in &case.lookups {
        let at_ns = exported.lookup.query.evaluated_at_ns.unwrap_or_default();
        for edge in &exported.lookup.edges {
            let (parent, child) = (edge.parent.as_str(), edge.child.as_str());
            let used = match edge.source {
                HopSource::Static(s) | HopSource::Exact(s) => vec![s],
                HopSource::Between { earlier, later, .. } => vec![earlier, later],
            };
            for sample in used {
                if edge.is_static {
                    let known = statics.iter().any(|v| {
                        v.parent == parent && v.child == child && bits(&v.sample) == bits(&sample)
                    });
                    if !known {
                        statics.push(StaticValue {
                            parent,
                            child,
                            sample,
                            first_used_ns: at_ns,
                        });
                    }
                } else if !seen.contains(&(parent, child, sample.stamp_ns)) {
                    seen.push((parent, child, sample.stamp_ns));
                    dynamic.insert(
                        (sample.stamp_ns, seen.len()),
                        Stamped {
                            parent,
                            child,
                            sample,
                        },
                    );
                }
            }
        }
    }
    (statics, dynamic.into_values().collect())
}

/// Writes the case to `path` as a ROS 2 MCAP bag.
///
/// # Errors
///
/// [`ExportError::Write`] naming the path when the file cannot be created or written.
///
/// # Examples
///
/// ```
/// use frame_audit::bag::{self, BagOptions};
/// use frame_audit::check::Tolerances;
/// use frame_audit::evidence::{EvidenceRecord, LookupEvidence, QueryTime};
/// use frame_audit::export::{self, Case};
/// use frame_audit::tree::{FrameTree, LookupTime};
/// use frame_audit::{Stamp, Transform};
///
/// let tree = FrameTree::new();
/// tree.set_static_transform(&Transform::builder("base_link", "lidar").translation_m([0.2, 0.0, 0.4]).build()?)?;
/// for (t_s, x) in [(1.0, 0.0), (2.0, 1.0)] {
///     tree.set_transform(
///         &Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(Stamp::from_secs_f64(t_s)?).build()?,
///     )?;
/// }
/// let at = Stamp::from_secs_f64(1.25)?;
/// let trace = tree.lookup_traced("odom", "lidar", at)?;
/// let mut record = EvidenceRecord::new(Tolerances::default(), [1.0, 0.0, 0.0]);
/// record.lookups.push(LookupEvidence::from_trace(&trace, QueryTime::At(at.nanos()), [1.0, 0.0, 0.0], &[]));
///
/// let path = std::env::temp_dir().join("frame-audit-export-doc.mcap");
/// let written = export::write_mcap(&Case::of(&record)?, &path)?;
/// assert_eq!((written.tf_messages, written.tf_static_messages), (2, 1));
/// let report = bag::audit_bag(&path, &BagOptions::default())?;
/// assert_eq!(report.bag.transforms, 3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_mcap(case: &Case, path: &Path) -> Result<McapSummary, ExportError> {
    let error = |reason: String| ExportError::Write {
        path: path.to_path_buf(),
        reason,
    };
    let (statics, dynamic) = samples(case);
    // The case refused stamps outside ROS time, so none is negative.
    let start_ns = dynamic
        .iter()
        .map(|d| d.sample.stamp_ns)
        .min()
        .or_else(|| statics.iter().map(|s| s.sample.stamp_ns).max())
        .unwrap_or(0)
        .max(0);
    // The first /tf_static message: the first value of every static edge; then each
    // later value of an edge on its own.
    let mut static_messages: Vec<(i64, Vec<Stamped<'_>>)> = vec![(start_ns, Vec::new())];
    let mut first_of: Vec<(&str, &str)> = Vec::new();
    for value in &statics {
        let stamped = Stamped {
            parent: value.parent,
            child: value.child,
            sample: value.sample,
        };
        if first_of.contains(&(value.parent, value.child)) {
            static_messages.push((value.first_used_ns.max(start_ns), vec![stamped]));
        } else {
            first_of.push((value.parent, value.child));
            static_messages[0].1.push(stamped);
        }
    }
    static_messages.retain(|(_, transforms)| !transforms.is_empty());
    static_messages.sort_by_key(|(at, _)| *at);

    let file = std::fs::File::create(path).map_err(|e| error(e.to_string()))?;
    let options = mcap::WriteOptions::new()
        .profile("ros2")
        .library(concat!(
            "frame-audit ",
            env!("CARGO_PKG_VERSION"),
            " export"
        ))
        .compression(None);
    let mut writer = options
        .create(BufWriter::new(file))
        .map_err(|e| error(e.to_string()))?;
    let schema = writer
        .add_schema(
            tf_message::SCHEMA_NAME,
            "ros2msg",
            tf_message::SCHEMA_TEXT.as_bytes(),
        )
        .map_err(|e| error(e.to_string()))?;
    let channel = |writer: &mut mcap::Writer<_>, topic: &str, is_static: bool| {
        let metadata = BTreeMap::from([(
            "offered_qos_profiles".to_owned(),
            tf_message::offered_qos_profiles(is_static),
        )]);
        writer.add_channel(schema, topic, "cdr", &metadata)
    };
    let tf = channel(&mut writer, "/tf", false).map_err(|e| error(e.to_string()))?;
    let tf_static = channel(&mut writer, "/tf_static", true).map_err(|e| error(e.to_string()))?;

    // Every message in log-time order, the statics first at a tie.
    let mut messages: Vec<(i64, u16, Vec<u8>)> = static_messages
        .iter()
        .map(|(at, transforms)| (*at, tf_static, tf_message::encode(transforms)))
        .collect();
    messages.extend(dynamic.iter().map(|d| {
        (
            d.sample.stamp_ns,
            tf,
            tf_message::encode(std::slice::from_ref(d)),
        )
    }));
    messages.sort_by_key(|(at, channel, _)| (*at, *channel != tf_static));
    let mut sequence: BTreeMap<u16, u32> = BTreeMap::new();
    for (at, channel_id, data) in &messages {
        let next = sequence.entry(*channel_id).or_insert(0);
        *next += 1;
        let log_time = u64::try_from(*at).unwrap_or(0);
        writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: *channel_id,
                    sequence: *next,
                    log_time,
                    publish_time: log_time,
                },
                data,
            )
            .map_err(|e| error(e.to_string()))?;
    }
    writer.finish().map_err(|e| error(e.to_string()))?;
    let log_times = messages
        .iter()
        .map(|(at, _, _)| u64::try_from(*at).unwrap_or(0));
    Ok(McapSummary {
        tf_messages: dynamic.len(),
        tf_static_messages: static_messages.len(),
        static_transforms: statics.len(),
        log_time_range_ns: (
            log_times.clone().min().unwrap_or(0),
            log_times.max().unwrap_or(0),
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::tf_message::{Stamped, encode};
    use crate::evidence::{PoseEvidence, SampleEvidence};

    #[test]
    fn the_cdr_bytes_decode_back_to_the_same_numbers() {
        let sample = SampleEvidence {
            stamp_ns: 1_700_000_000_123_456_789,
            pose: PoseEvidence {
                quat_xyzw: [0.5, -0.5, 0.5, -0.5],
                translation_m: [0.12075, 0.1 + 0.2, -1e-300],
            },
            linear_rows: None,
        };
        let bytes = encode(&[
            Stamped {
                parent: "base_link",
                child: "camera_link",
                sample,
            },
            Stamped {
                parent: "camera_link",
                child: "x",
                sample,
            },
        ]);
        let decoded = crate::bag::decode_tf_message(&bytes).unwrap();
        assert_eq!(decoded.len(), 2);
        assert_eq!(decoded[0].parent, "base_link");
        assert_eq!(decoded[1].child, "x");
        assert_eq!(decoded[1].stamp_ns, sample.stamp_ns);
        assert_eq!(decoded[1].rotation_xyzw, sample.pose.quat_xyzw);
        assert_eq!(
            decoded[1].translation_m.map(f64::to_bits),
            sample.pose.translation_m.map(f64::to_bits)
        );
    }
}
