<?xml version="1.0"?>
<!-- A 2-DOF robot head (yaw, pitch) with the ranges of the Furhat head in seed 004:
     68 deg of yaw (+-34 deg) and 28 deg of pitch (+-14 deg). Written for mimic. -->
<robot name="head_2dof">
  <link name="base"/>
  <joint name="HeadYaw" type="revolute">
    <parent link="base"/>
    <child link="neck"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.593412" upper="0.593412" velocity="3.0" effort="2.0"/>
  </joint>
  <link name="neck"/>
  <joint name="HeadPitch" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.244346" upper="0.244346" velocity="3.0" effort="2.0"/>
  </joint>
  <link name="head"/>
  <joint name="camera_joint" type="fixed">
    <parent link="head"/>
    <child link="camera"/>
    <origin xyz="0.08 0 0.06" rpy="-1.5708 0 -1.5708"/>
  </joint>
  <link name="camera"/>
</robot>
