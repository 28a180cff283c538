<robot name="robot_renamed">
  <link name="base_link"/>
  <link name="camera_colour_optical_frame"/>
  <link name="camera_link"/>
  <link name="laser"/>
  <link name="pan_link"/>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/>
    <child link="camera_link"/>
    <origin xyz="0.12 0.0 0.31" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="optical_joint" type="fixed">
    <parent link="camera_link"/>
    <child link="camera_colour_optical_frame"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.0 -1.5707963267948966"/>
  </joint>
  <joint name="laser_joint" type="fixed">
    <parent link="base_link"/>
    <child link="laser"/>
    <origin xyz="0.2 0.0 0.15" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="pan_link"/>
    <origin xyz="0.0 0.0 0.4" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/>
  </joint>
</robot>
