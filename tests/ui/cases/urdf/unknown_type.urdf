<?xml version="1.0"?>
<robot name="r">
  <link name="base"/>
  <link name="arm"/>
  <joint name="hinge" type="spherical">
    <parent link="base"/><child link="arm"/>
  </joint>
</robot>
