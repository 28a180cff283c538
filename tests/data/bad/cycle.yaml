schema_version: 1
edges:
  - {parent: a, child: b, rpy: [0, 0, 0], translation: [0, 0, 0]}
  - {parent: b, child: c, rpy: [0, 0, 0], translation: [0, 0, 0]}
  - {parent: c, child: a, rpy: [0, 0, 0], translation: [0, 0, 0]}
