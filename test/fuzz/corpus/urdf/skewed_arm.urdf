<?xml version="1.0"?>
<!-- Oracle fixture: non-trivial joint origins (rpy), oblique axes, off-diagonal and rotated
     inertias, fixed links with mass between moving joints and one fixed to the base. -->
<robot name="skewed">
  <link name="arm_base"/>
  <joint name="base_plate_mount" type="fixed"><parent link="arm_base"/><child link="base_plate"/><origin xyz="0.01 -0.02 0.03" rpy="0.1 -0.2 0.3"/></joint>
  <link name="base_plate">
    <inertial><origin xyz="0.01 0 0.01"/><mass value="0.3"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base_plate"/><child link="l1"/><origin xyz="0.02 0.01 0.05" rpy="0.3 0.1 -0.4"/><axis xyz="0 0.2 1"/><limit lower="-3" upper="3" velocity="2" effort="5"/></joint>
  <link name="l1">
    <inertial><origin xyz="0.01 0.02 0.03" rpy="0.2 0.4 0.6"/><mass value="0.2"/><inertia ixx="2e-4" ixy="1e-5" ixz="-2e-5" iyy="3e-4" iyz="3e-5" izz="1.5e-4"/></inertial>
  </link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.0 0.03 0.04" rpy="-0.5 0.2 0.1"/><axis xyz="0.1 1 0"/><limit lower="-3" upper="3" velocity="2" effort="5"/></joint>
  <link name="l2">
    <inertial><origin xyz="0.12 0.01 -0.01" rpy="0 0.3 0"/><mass value="0.4"/><inertia ixx="1e-4" ixy="2e-5" ixz="1e-5" iyy="2.2e-3" iyz="-1e-5" izz="2.1e-3"/></inertial>
  </link>
  <joint name="elbow_cover_mount" type="fixed"><parent link="l2"/><child link="elbow_cover"/><origin xyz="0.25 0 0.01" rpy="0.5 0 0"/></joint>
  <link name="elbow_cover">
    <inertial><origin xyz="0.01 0 0" rpy="0.1 0.1 0.1"/><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="3e-5"/></inertial>
  </link>
  <joint name="j3" type="revolute"><parent link="elbow_cover"/><child link="l3"/><origin xyz="0.0 0.0 0.0" rpy="-0.5 0.1 0"/><axis xyz="0 1 0.1"/><limit lower="-3" upper="3" velocity="2" effort="5"/></joint>
  <link name="l3">
    <inertial><origin xyz="0.1 0 0.01"/><mass value="0.35"/><inertia ixx="8e-5" ixy="0" ixz="1e-5" iyy="1.6e-3" iyz="0" izz="1.6e-3"/></inertial>
  </link>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0.22 0.01 0" rpy="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="2" effort="5"/></joint>
  <link name="l4">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.15"/><inertia ixx="4e-5" ixy="0" ixz="0" iyy="6e-5" iyz="0" izz="6e-5"/></inertial>
  </link>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="0.04 0 0.005" rpy="0.1 0 0"/><axis xyz="1 0.05 0"/><limit lower="-3" upper="3" velocity="2" effort="5"/></joint>
  <link name="l5">
    <inertial><origin xyz="0.01 0.001 0"/><mass value="0.15"/><inertia ixx="5e-5" ixy="0" ixz="0" iyy="4e-5" iyz="0" izz="4e-5"/></inertial>
  </link>
  <joint name="ft_mount" type="fixed"><parent link="l5"/><child link="ft_sensor"/><origin xyz="0.02 0 0" rpy="0 0 0.7"/></joint>
  <link name="ft_sensor"/>
  <joint name="probe_mount" type="fixed"><parent link="ft_sensor"/><child link="probe"/><origin xyz="0.01 0 0" rpy="0.2 0 0"/></joint>
  <link name="probe">
    <inertial><origin xyz="0.03 0.002 0.001" rpy="0.3 0 0"/><mass value="0.25"/><inertia ixx="8e-5" ixy="1e-6" ixz="0" iyy="1.4e-4" iyz="0" izz="1.4e-4"/></inertial>
  </link>
  <joint name="tip" type="fixed"><parent link="probe"/><child link="tool_tip"/><origin xyz="0.07 0 0" rpy="0 0.1 0"/></joint>
  <link name="tool_tip"/>
</robot>
