robot_extent_m: 0
