<?xml version="1.0"?>
<!-- A differential-drive base with a lidar, a pan-tilt RGB camera and its optical frame.
     Written for frame-audit's tests (MIT OR Apache-2.0, like the project). The link
     "camera_mount" shares its name with the joint that carries the pan-tilt head. -->
<robot name="mobile_base">
  <link name="base_footprint"/>
  <link name="base_link"/>
  <link name="left_wheel"/>
  <link name="right_wheel"/>
  <link name="laser"/>
  <link name="camera_mount"/>
  <link name="pan_link"/>
  <link name="camera_link"/>
  <link name="camera_optical_frame"/>

  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.16 -0.03" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <!-- The right wheel's axis points the other way, as many drivers write it. -->
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.16 -0.03" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 -1"/>
  </joint>
  <joint name="laser_joint" type="fixed">
    <parent link="base_link"/>
    <child link="laser"/>
    <origin xyz="0.12 0 0.21" rpy="0 0 3.141592653589793"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <parent link="base_link"/>
    <child link="camera_mount"/>
    <origin xyz="0.1 0 0.35" rpy="0 0 0"/>
  </joint>
  <joint name="pan_joint" type="revolute">
    <parent link="camera_mount"/>
    <child link="pan_link"/>
    <origin xyz="0 0 0.04"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="1.0" velocity="2.0"/>
  </joint>
  <!-- Tilt about an axis written unnormalised and oblique. -->
  <joint name="tilt_joint" type="revolute">
    <parent link="pan_link"/>
    <child link="camera_link"/>
    <origin xyz="0.02 0 0.03" rpy="0 0.1 0"/>
    <axis xyz="0 2 0.5"/>
    <limit lower="-0.8" upper="0.8" effort="1.0" velocity="2.0"/>
  </joint>
  <joint name="camera_optical_joint" type="fixed">
    <parent link="camera_link"/>
    <child link="camera_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
</robot>
