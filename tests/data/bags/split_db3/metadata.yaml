rosbag2_bagfile_information:
  version: 8
  storage_identifier: sqlite3
  duration:
    nanoseconds: 3950000000
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  message_count: 141
  topics_with_message_count:
    - topic_metadata:
        name: /tf_static
        type: tf2_msgs/msg/TFMessage
        serialization_format: cdr
        offered_qos_profiles: ''
      message_count: 1
    - topic_metadata:
        name: /tf
        type: tf2_msgs/msg/TFMessage
        serialization_format: cdr
        offered_qos_profiles: ''
      message_count: 120
    - topic_metadata:
        name: /target
        type: geometry_msgs/msg/PointStamped
        serialization_format: cdr
        offered_qos_profiles: ''
      message_count: 20
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
    - split_db3_0.db3
    - split_db3_1.db3
  files:
    - path: split_db3_0.db3
      starting_time:
        nanoseconds_since_epoch: 1700000000000000000
      duration:
        nanoseconds: 1950000000
      message_count: 71
    - path: split_db3_1.db3
      starting_time:
        nanoseconds_since_epoch: 1700000002000000000
      duration:
        nanoseconds: 1950000000
      message_count: 70
  custom_data: ~
  ros_distro: humble
