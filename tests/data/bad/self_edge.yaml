schema_version: 1
edges:
  - {parent: base_link, child: base_link, rpy: [0, 0, 0], translation: [0, 0, 0]}
