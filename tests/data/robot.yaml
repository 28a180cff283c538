# A small mobile robot: map -> odom -> base_link -> camera, with a tool point.
schema_version: 1
frames:
  - {name: base_link, convention: flu}
  - {name: camera_link, convention: flu}
  - {name: camera_optical_frame, convention: optical}
edges:
  - parent: map
    child: odom
    static: true
    authority: slam
    quat_xyzw: [0, 0, 0, 1]
    translation: [2.0, 1.0, 0.0]
  - parent: odom
    child: base_link
    authority: wheel_odometry
    samples:
      - {stamp_ns: 1000000000, quat_xyzw: [0, 0, 0, 1], translation: [0.5, 0, 0]}
      - {stamp: 1.1, rpy_deg: [0, 0, 5], translation: [0.55, 0, 0]}
      - {stamp: 1.2, rpy_deg: [0, 0, 10], translation: [0.6, 0.01, 0]}
  - parent: base_link
    child: camera_link
    static: true
    unit: mm
    authority: calibration.yaml
    rpy: [0.0, 0.35, 0.05]
    translation: [120.75, 0.0, 310.0]
  - parent: camera_link
    child: camera_optical_frame
    static: true
    authority: camera_driver
    quat_xyzw: [-0.5, 0.5, -0.5, 0.5]
    translation: [0, 0, 0]
