schema_version: 1
frames:
  - {name: camera_optical_frame, convention: opencv}
edges: []
