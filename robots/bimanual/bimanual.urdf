<?xml version="1.0"?>
<!-- A generic bimanual robot for Cartesian teleoperation: a torso with two 6-DOF arms
     (upper arm 0.30 m, forearm 0.28 m). Written for mimic. -->
<robot name="bimanual">
  <link name="torso"/>
  <joint name="LeftShoulderYaw" type="revolute">
    <parent link="torso"/>
    <child link="l_link1"/>
    <origin xyz="0 0.2 0.45" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" velocity="2.0" effort="30"/>
  </joint>
  <link name="l_link1"/>
  <joint name="LeftShoulderPitch" type="revolute">
    <parent link="l_link1"/>
    <child link="l_link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="2.0" effort="30"/>
  </joint>
  <link name="l_link2"/>
  <joint name="LeftShoulderRoll" type="revolute">
    <parent link="l_link2"/>
    <child link="l_link3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="1.6" velocity="2.0" effort="30"/>
  </joint>
  <link name="l_link3"/>
  <joint name="LeftElbow" type="revolute">
    <parent link="l_link3"/>
    <child link="l_link4"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.1" velocity="2.5" effort="30"/>
  </joint>
  <link name="l_link4"/>
  <joint name="LeftWristPitch" type="revolute">
    <parent link="l_link4"/>
    <child link="l_link5"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" velocity="3.0" effort="30"/>
  </joint>
  <link name="l_link5"/>
  <joint name="LeftWristRoll" type="revolute">
    <parent link="l_link5"/>
    <child link="l_link6"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="3.0" effort="30"/>
  </joint>
  <link name="l_link6"/>
  <joint name="l_tool_joint" type="fixed">
    <parent link="l_link6"/>
    <child link="l_tool"/>
    <origin xyz="0 0 -0.10" rpy="0 0 0"/>
  </joint>
  <link name="l_tool"/>
  <joint name="RightShoulderYaw" type="revolute">
    <parent link="torso"/>
    <child link="r_link1"/>
    <origin xyz="0 -0.2 0.45" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" velocity="2.0" effort="30"/>
  </joint>
  <link name="r_link1"/>
  <joint name="RightShoulderPitch" type="revolute">
    <parent link="r_link1"/>
    <child link="r_link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="2.0" effort="30"/>
  </joint>
  <link name="r_link2"/>
  <joint name="RightShoulderRoll" type="revolute">
    <parent link="r_link2"/>
    <child link="r_link3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="1.6" velocity="2.0" effort="30"/>
  </joint>
  <link name="r_link3"/>
  <joint name="RightElbow" type="revolute">
    <parent link="r_link3"/>
    <child link="r_link4"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.1" velocity="2.5" effort="30"/>
  </joint>
  <link name="r_link4"/>
  <joint name="RightWristPitch" type="revolute">
    <parent link="r_link4"/>
    <child link="r_link5"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" velocity="3.0" effort="30"/>
  </joint>
  <link name="r_link5"/>
  <joint name="RightWristRoll" type="revolute">
    <parent link="r_link5"/>
    <child link="r_link6"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="3.0" effort="30"/>
  </joint>
  <link name="r_link6"/>
  <joint name="r_tool_joint" type="fixed">
    <parent link="r_link6"/>
    <child link="r_tool"/>
    <origin xyz="0 0 -0.10" rpy="0 0 0"/>
  </joint>
  <link name="r_tool"/>
  <joint name="camera_joint" type="fixed">
    <parent link="torso"/>
    <child link="camera"/>
    <origin xyz="0.10 0 0.75" rpy="-1.5708 0 -1.5708"/>
  </joint>
  <link name="camera"/>
</robot>
