# A mobile base with a camera whose mount was stored inverted: the edge
# base_link -> camera_link holds camera_link_from_base_link (the inverse of
# rpy [0, 0.3, 0.1], translation [0.12, 0, 0.31]). `correct_mount.yaml` is the same
# robot with the mount as calibrated.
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
    quat_xyzw: [0.0074687937183920677, -0.14925137372094469, -0.049417957074116531, 0.98753537155963367]
    translation: [-0.022456390245632341, 0.011980009997619378, -0.33143957201516056]
