robot_extend_m: 5
