# The robot of `inverted_mount.yaml` with the camera mount as calibrated
# (base_link_from_camera_link).
schema_version: 1
edges:
  - parent: odom
    child: base_link
    samples:
      - {stamp: 1.0, rpy: [0, 0, 0], translation: [1.0, 0.5, 0.0]}
      - {stamp: 2.0, rpy: [0, 0, 0.2], translation: [1.5, 0.5, 0.0]}
  - parent: base_link
    child: camera_link
    static: true
    authority: calibration.yaml
    rpy: [0.0, 0.3, 0.1]
    translation: [0.12, 0.0, 0.31]
