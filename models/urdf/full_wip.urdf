<?xml version="1.0"?>
<!-- The full wheeled inverted pendulum of models/src/full_wip.rs with its default parameters,
     as a URDF: the chassis is the root (placed by `base = [...]` in models/src/urdf_wip.rs), the
     pendulum body pitches about the axle (joint `alpha`), and the wheels spin about it
     (`theta_r` at y = -d/2, `theta_l` at y = +d/2, d = 0.3 m the full track).
     Axes: x forward, y to the left, z up. Units: kg, m, kg m^2. -->
<robot name="full_wip">
  <link name="chassis">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="pendulum">
    <inertial>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0.01" iyy="0.15" iyz="0" izz="0.06"/>
    </inertial>
  </link>
  <link name="wheel_r">
    <inertial>
      <mass value="0.3"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.00096" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <link name="wheel_l">
    <inertial>
      <mass value="0.3"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.00096" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <joint name="alpha" type="continuous">
    <parent link="chassis"/>
    <child link="pendulum"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="theta_r" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_r"/>
    <origin xyz="0 -0.15 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="2.5" velocity="60"/>
  </joint>
  <joint name="theta_l" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_l"/>
    <origin xyz="0 0.15 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="2.5" velocity="60"/>
  </joint>
</robot>
