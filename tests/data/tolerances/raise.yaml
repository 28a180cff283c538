robot_extent_m: 500.0
max_age_ns: 50000000
