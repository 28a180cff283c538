# Joint values for arm.urdf (radians, metres). The elbow is past its limit on purpose.
shoulder_pan_joint: 0.4
shoulder_lift_joint: -1.2
elbow_joint: 3.3
wrist_1_joint: -0.9
wrist_2_joint: 1.1
wrist_3_joint: 0.7
left_finger_joint: 0.015
