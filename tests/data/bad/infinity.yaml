schema_version: 1
edges:
  - parent: base_link
    child: camera_link
    rpy: [0, 0, 0]
    translation: [.inf, 0, 0]
