schema_version: 1
edges:
  - parent: base_link
    child: camera_link
    rpy: [0, .nan, 0]
    translation: [0, 0, 0]
