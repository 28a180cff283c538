rosbag2_bagfile_information:
  version: 8
  storage_identifier: mcap
  duration:
    nanoseconds: 3950000000
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  message_count: 143
  topics_with_message_count:
    - topic_metadata:
        name: /tf_static
        type: tf2_msgs/msg/TFMessage
        serialization_format: cdr
        offered_qos_profiles: ''
      message_count: 3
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
    - split_statics_resent_0.mcap
    - split_statics_resent_1.mcap
    - split_statics_resent_2.mcap
  files:
    - path: split_statics_resent_0.mcap
      starting_time:
        nanoseconds_since_epoch: 1700000000000000000
      duration:
        nanoseconds: 1300000000
      message_count: 49
    - path: split_statics_resent_1.mcap
      starting_time:
        nanoseconds_since_epoch: 1700000001350000000
      duration:
        nanoseconds: 1260000000
      message_count: 47
    - path: split_statics_resent_2.mcap
      starting_time:
        nanoseconds_since_epoch: 1700000002650000000
      duration:
        nanoseconds: 1300000000
      message_count: 47
  custom_data: ~
  ros_distro: humble
