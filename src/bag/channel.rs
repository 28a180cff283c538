//! What the audit does with each topic of a bag: read its transforms, read the frame of
//! its header, count it as an unknown schema, or skip it.

use super::options::BagOptions;

/// The ROS 2 type name of transform messages.
pub(crate) const TF_MESSAGE: &str = "tf2_msgs/msg/TFMessage";

/// What to do with the messages of one channel (an MCAP channel or a sqlite3 topic).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ChannelRole {
    /// `TFMessage` in CDR on a selected topic.
    Transforms {
        /// The topic name.
        topic: String,
        /// Whether it holds static edges.
        is_static: bool,
    },
    /// A CDR message that starts with a `std_msgs/Header`: its `frame_id` is a frame
    /// lookups will ask for.
    Header {
        /// The topic name.
        topic: String,
    },
    /// A selected transform topic whose type or encoding is not `TFMessage` in CDR.
    UnknownSchema {
        /// The topic name.
        topic: String,
        /// The schema (type) name and message encoding found.
        found: String,
    },
    /// Anything else.
    Skip,
}

/// Common ROS 2 types whose first field is `std_msgs/Header header`, for storages that
/// carry no schema text (sqlite3).
const HEADER_FIRST_TYPES: &[&str] = &[
    "sensor_msgs/msg/Image",
    "sensor_msgs/msg/CompressedImage",
    "sensor_msgs/msg/CameraInfo",
    "sensor_msgs/msg/PointCloud2",
    "sensor_msgs/msg/LaserScan",
    "sensor_msgs/msg/Imu",
    "sensor_msgs/msg/NavSatFix",
    "sensor_msgs/msg/JointState",
    "sensor_msgs/msg/Range",
    "sensor_msgs/msg/MultiEchoLaserScan",
    "sensor_msgs/msg/PointCloud",
    "sensor_msgs/msg/MagneticField",
    "sensor_msgs/msg/FluidPressure",
    "sensor_msgs/msg/Temperature",
    "sensor_msgs/msg/RelativeHumidity",
    "sensor_msgs/msg/Illuminance",
    "sensor_msgs/msg/TimeReference",
    "sensor_msgs/msg/BatteryState",
    "sensor_msgs/msg/Joy",
    "sensor_msgs/msg/MultiDOFJointState",
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PointStamped",
    "geometry_msgs/msg/TwistStamped",
    "geometry_msgs/msg/AccelStamped",
    "geometry_msgs/msg/WrenchStamped",
    "geometry_msgs/msg/Vector3Stamped",
    "geometry_msgs/msg/QuaternionStamped",
    "geometry_msgs/msg/PolygonStamped",
    "geometry_msgs/msg/InertiaStamped",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "geometry_msgs/msg/TwistWithCovarianceStamped",
    "geometry_msgs/msg/AccelWithCovarianceStamped",
    "nav_msgs/msg/Odometry",
    "nav_msgs/msg/Path",
    "nav_msgs/msg/OccupancyGrid",
    "nav_msgs/msg/GridCells",
    "vision_msgs/msg/Detection2D",
    "vision_msgs/msg/Detection2DArray",
    "vision_msgs/msg/Detection3D",
    "vision_msgs/msg/Detection3DArray",
    "vision_msgs/msg/Classification",
    "vision_msgs/msg/LabelInfo",
    "vision_msgs/msg/VisionInfo",
    "visualization_msgs/msg/Marker",
    "std_msgs/msg/Header",
];

/// Whether messages of this type start with a `std_msgs/Header`: from the `ros2msg`
/// schema text when there is one (its first field), else from the list of common types.
pub(crate) fn starts_with_header(type_name: &str, schema_text: Option<&str>) -> bool {
    if type_name == "std_msgs/msg/Header" {
        return true;
    }
    if let Some(text) = schema_text {
        // Constants (`uint8 STATUS_FIX=0`, as NavSatFix and Marker list before their
        // header) are no fields.
        let first_field = text
            .lines()
            .map(|line| line.split('#').next().unwrap_or("").trim())
            .find(|line| !line.is_empty() && !line.contains('='));
        return first_field.is_some_and(|field| {
            let mut words = field.split_whitespace();
            let ty = words.next().unwrap_or("");
            matches!(ty, "std_msgs/Header" | "std_msgs/msg/Header" | "Header")
                && words.next().is_some()
        });
    }
    // The whole `geometry_msgs/*Stamped` family starts with its header.
    let stamped = type_name.starts_with("geometry_msgs/msg/") && type_name.ends_with("Stamped");
    stamped || HEADER_FIRST_TYPES.contains(&type_name)
}

/// The role of a channel with this topic, type name, message encoding and schema text.
pub(crate) fn role_of(
    topic: &str,
    type_name: &str,
    message_encoding: &str,
    schema_text: Option<&str>,
    options: &BagOptions,
) -> ChannelRole {
    let cdr = message_encoding == "cdr";
    if let Some(is_static) = options.transform_topic(topic) {
        if cdr && type_name == TF_MESSAGE {
            return ChannelRole::Transforms {
                topic: topic.to_owned(),
                is_static,
            };
        }
        return ChannelRole::UnknownSchema {
            topic: topic.to_owned(),
            found: format!("type \"{type_name}\" in encoding \"{message_encoding}\""),
        };
    }
    let named = options.sensor_topics.iter().any(|t| t == topic);
    if cdr && type_name != TF_MESSAGE && (named || starts_with_header(type_name, schema_text)) {
        return ChannelRole::Header {
            topic: topic.to_owned(),
        };
    }
    ChannelRole::Skip
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_first_types_are_recognised_from_schema_text() {
        let text = "# a comment\nstd_msgs/Header header\nuint32 height\n";
        assert!(starts_with_header("my_msgs/msg/Thing", Some(text)));
        assert!(!starts_with_header(
            "my_msgs/msg/Thing",
            Some("uint32 height\n")
        ));
        let constants_first =
            "int8 STATUS_NO_FIX =  -1 # comment\nuint8 ADD=0\n\nstd_msgs/Header header\n";
        assert!(starts_with_header("my_msgs/msg/Fix", Some(constants_first)));
        assert!(starts_with_header("sensor_msgs/msg/Imu", None));
        assert!(starts_with_header("vision_msgs/msg/Detection2DArray", None));
        assert!(starts_with_header("geometry_msgs/msg/WrenchStamped", None));
        assert!(starts_with_header(
            "geometry_msgs/msg/TransformStamped",
            None
        ));
        assert!(!starts_with_header("geometry_msgs/msg/Pose", None));
        assert!(!starts_with_header("std_msgs/msg/String", None));
    }

    #[test]
    fn a_named_sensor_topic_is_read_for_its_header_whatever_its_type() {
        let mut options = BagOptions::default();
        let role = role_of("/thing", "my_msgs/msg/Thing", "cdr", None, &options);
        assert_eq!(role, ChannelRole::Skip);
        options.sensor_topics.push("/thing".into());
        let role = role_of("/thing", "my_msgs/msg/Thing", "cdr", None, &options);
        assert_eq!(
            role,
            ChannelRole::Header {
                topic: "/thing".into()
            }
        );
    }

    #[test]
    fn tf_topics_with_another_type_are_unknown_schema() {
        let options = BagOptions::default();
        let role = role_of("/tf", "std_msgs/msg/String", "cdr", None, &options);
        assert!(matches!(role, ChannelRole::UnknownSchema { .. }));
        let role = role_of("/tf_static", TF_MESSAGE, "cdr", None, &options);
        assert_eq!(
            role,
            ChannelRole::Transforms {
                topic: "/tf_static".into(),
                is_static: true
            }
        );
    }
}
