schema_version: 1
edges:
  - {parent: base_link, child: camera_link, rpy: [0, 0, 0], translation: [0, 0, 0]}
  - {parent: tool0, child: camera_link, rpy: [0, 0, 0], translation: [0, 0, 0]}
