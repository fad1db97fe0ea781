<?xml version="1.0"?>
<!--
  5-DoF NDT arm with a 6-axis F/T sensor and an ultrasonic thickness probe.

  Arm base frame (arm_base): x forward, y right, z down, i.e. aligned with the body FRD frame
  when the mounting rotation is identity. The mounting pose on the airframe is a parameter set,
  not part of this file. At q = 0 the arm is stretched along +x and the probe tip is 0.60 m ahead
  of the base (note: q = 0 is a kinematic singularity, the three pitch axes are collinear).

  Joint sign conventions (right hand rule about the axis):
    shoulder_yaw   about +z (down):  positive turns the arm to the right
    shoulder_pitch about +y (right): positive lifts the arm (x towards -z, i.e. up)
    elbow_pitch, wrist_pitch about +y, same sense
    wrist_roll     about +x (along the probe axis)

  Frames used by the controller: ft_sensor (sensor measuring face, x along the probe) and
  tool_tip (probe tip, x = approach direction out of the tip). Mass 1.50 kg in total; the root
  link carries no inertia (KDL ignores it, and it is part of the airframe anyway).
  Masses: shoulder 0.20, upper arm 0.40, forearm 0.35, wrist 0.15, roll flange + sensor body 0.15,
  probe end-effector (beyond the sensor: what the sensor carries) 0.25 kg.
-->
<robot name="ndt_arm">
  <link name="arm_base"/>

  <joint name="shoulder_yaw" type="revolute">
    <parent link="arm_base"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" velocity="3.0" effort="6.0"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <mass value="0.20"/>
      <inertia ixx="2.0e-4" ixy="0" ixz="0" iyy="2.0e-4" iyz="0" izz="1.5e-4"/>
    </inertial>
  </link>

  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.57" upper="1.57" velocity="3.0" effort="15.0"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="0.40"/>
      <inertia ixx="1.0e-4" ixy="0" ixz="0" iyy="2.2e-3" iyz="0" izz="2.2e-3"/>
    </inertial>
  </link>

  <joint name="elbow_pitch" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="2.4" velocity="3.0" effort="9.0"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="0.13 0 0" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="8.0e-5" ixy="0" ixz="0" iyy="1.6e-3" iyz="0" izz="1.6e-3"/>
    </inertial>
  </link>

  <joint name="wrist_pitch" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_link"/>
    <origin xyz="0.22 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" velocity="4.0" effort="4.0"/>
  </joint>
  <link name="wrist_link">
    <inertial>
      <origin xyz="0.025 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="4.0e-5" ixy="0" ixz="0" iyy="6.0e-5" iyz="0" izz="6.0e-5"/>
    </inertial>
  </link>

  <joint name="wrist_roll" type="revolute">
    <parent link="wrist_link"/>
    <child link="flange_link"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" velocity="5.0" effort="2.0"/>
  </joint>
  <link name="flange_link">
    <inertial>
      <origin xyz="0.012 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="5.0e-5" ixy="0" ixz="0" iyy="4.0e-5" iyz="0" izz="4.0e-5"/>
    </inertial>
  </link>

  <!-- F/T sensor measuring face: everything beyond it is the payload the sensor carries. -->
  <joint name="ft_sensor_mount" type="fixed">
    <parent link="flange_link"/>
    <child link="ft_sensor"/>
    <origin xyz="0.02 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ft_sensor"/>

  <!-- Probe end-effector: echometer housing, gel pump, flange (0.25 kg). -->
  <joint name="probe_mount" type="fixed">
    <parent link="ft_sensor"/>
    <child link="probe_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="probe_link">
    <inertial>
      <origin xyz="0.035 0 0" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="8.0e-5" ixy="0" ixz="0" iyy="1.4e-4" iyz="0" izz="1.4e-4"/>
    </inertial>
  </link>

  <joint name="tool_tip_mount" type="fixed">
    <parent link="probe_link"/>
    <child link="tool_tip"/>
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool_tip"/>
</robot>
