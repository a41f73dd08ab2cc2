<?xml version="1.0"?>
<!-- Written for the tests: a two-joint arm whose joints turn about tilted axes, whose frames are
     rotated by general rpy angles, with a fixed-joint tool welded on and a prismatic slider
     along a tilted axis. Exercises every path of the URDF reader but floating/planar/mimic. -->
<robot name="offaxis">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0.1 0.02 -0.2" rpy="0.3 -0.2 0.5"/>
      <mass value="1.7"/>
      <inertia ixx="0.03" ixy="0.001" ixz="-0.002" iyy="0.025" iyz="0.0015" izz="0.012"/>
    </inertial>
  </link>
  <link name="lower">
    <inertial>
      <origin xyz="0.0 0.05 -0.15" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.009" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="tool">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <link name="slider">
    <inertial>
      <mass value="0.25"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.5" rpy="0.1 0.2 -0.3"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2" upper="2" effort="40" velocity="3"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0.05 0 -0.4" rpy="1.57079632679 0 0"/>
    <axis xyz="1 1 1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="lower"/>
    <child link="tool"/>
    <origin xyz="0 0.1 -0.3" rpy="0 0.4 0"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="tool"/>
    <child link="slider"/>
    <origin xyz="0 0 0.05" rpy="0 0 0.7"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.1" effort="20" velocity="0.5"/>
  </joint>
</robot>
