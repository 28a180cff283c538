schema_version: 2
edges: []
