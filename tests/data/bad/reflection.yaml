schema_version: 1
edges:
  - {parent: base_link, child: camera_link, static: true, matrix: [[1, 0, 0], [0, -1, 0], [0, 0, 1]], translation: [0.1, 0, 0.3]}
