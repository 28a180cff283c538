schema_version: 1
edges:
  - parent: base_link
    child: camera_link
    quat_xyzw: [0, 0, 1]
    translation: [0, 0, 0]
