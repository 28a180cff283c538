no_such_joint: 1.0
