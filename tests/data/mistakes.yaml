# A robot with one of each classic frame mistake, for `frame-audit check`.
schema_version: 1
frames:
  - {name: camera_link, convention: flu}
  - {name: camera_optical_frame, convention: optical}
edges:
  # SLAM runs until 3 s ...
  - parent: map
    child: odom
    authority: slam
    samples:
      - {stamp: 1.0, quat_xyzw: [0, 0, 0, 1], translation: [0, 0, 0]}
      - {stamp: 2.0, quat_xyzw: [0, 0, 0, 1], translation: [0.01, 0, 0]}
      - {stamp: 3.0, quat_xyzw: [0, 0, 0, 1], translation: [0.02, 0, 0]}
  # ... but odometry stopped at 1 s: a stale edge.
  - parent: odom
    child: base_link
    authority: wheel_odometry
    samples:
      - {stamp: 0.5, quat_xyzw: [0, 0, 0, 1], translation: [0.5, 0, 0]}
      - {stamp: 1.0, quat_xyzw: [0, 0, 0, 1], translation: [0.6, 0, 0]}
  # Millimetres declared as metres.
  - parent: base_link
    child: camera_link
    static: true
    authority: calibration.yaml
    rpy: [0.0, 0.35, 0.05]
    translation: [120.75, 0.0, 310.0]
  # The optical frame read as a body frame: no optical rotation.
  - parent: camera_link
    child: camera_optical_frame
    static: true
    authority: camera_driver
    quat_xyzw: [0, 0, 0, 1]
    translation: [0, 0, 0]
  # A tool offset whose value is not the product it says it was computed from.
  - parent: base_link
    child: tool0
    static: true
    authority: hand_eye.py
    rpy_deg: [0, 0, -90]
    translation: [0.3, 0.0, 0.2]
    composed_from:
      - {rpy_deg: [0, 0, 90], translation: [0.3, 0.0, 0.2]}
      - {quat_xyzw: [0, 0, 0, 1], translation: [0, 0, 0]}
