<?xml version="1.0"?>
<robot name="broken">
  <link name="arm_base"/>
  <joint name="j1" type="revolute">
    <parent link="arm_base"/>
    <child link="l1"
</robot>
