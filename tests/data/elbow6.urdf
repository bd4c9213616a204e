<?xml version="1.0"?>
<!--
  A small 6-joint elbow arm with a spherical wrist, for the tests of uvms (not the Zebra-Zero):
  joint1 yaw (z) at the base, joint2 and joint3 pitch (y) with a 0.30 m upper arm and a
  0.25 m forearm along x, then a roll-pitch-roll (x-y-x) wrist whose three axes meet at the
  wrist centre (wrist_link). The tool tip (tool_link) is 0.12 m along the wrist's x, with its
  z axis along that x (rpy 0 pi/2 0): the tool's axes are not the wrist's.
-->
<robot name="elbow6">
  <link name="base_link"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="l1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="20" velocity="1.5"/>
  </joint>
  <link name="l1"/>
  <joint name="j2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="20" velocity="1.5"/>
  </joint>
  <link name="l2"/>
  <joint name="j3" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="15" velocity="1.5"/>
  </joint>
  <link name="l3"/>
  <joint name="j4" type="revolute">
    <parent link="l3"/>
    <child link="l4"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="5" velocity="2.0"/>
  </joint>
  <link name="l4"/>
  <joint name="j5" type="revolute">
    <parent link="l4"/>
    <child link="l5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="5" velocity="2.0"/>
  </joint>
  <link name="l5"/>
  <joint name="j6" type="revolute">
    <parent link="l5"/>
    <child link="l6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="5" velocity="2.0"/>
  </joint>
  <link name="l6"/>
  <joint name="wrist_fixed" type="fixed">
    <parent link="l6"/>
    <child link="wrist_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="wrist_link"/>
  <joint name="tool_fixed" type="fixed">
    <parent link="wrist_link"/>
    <child link="tool_link"/>
    <origin xyz="0.12 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="tool_link"/>
</robot>
