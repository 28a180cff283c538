schema_version: 1
edges:
  - parent: base_link
    child: camera_link
    colour: red
    rpy: [0, 0, 0]
    translation: [0, 0, 0]
