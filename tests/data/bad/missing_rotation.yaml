schema_version: 1
edges:
  - parent: base_link
    child: camera_link
    translation: [0, 0, 0]
