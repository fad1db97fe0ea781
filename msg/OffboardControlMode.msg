# Which setpoint kinds an offboard source (a companion over DDS) sends, PX4 semantics; its
# heartbeat. Published by dds_bridge from rt/fmu/in/offboard_control_mode. omnindt's offboard mode
# follows trajectory setpoints (position, velocity, acceleration); the bridge refuses the others.
uint64 timestamp		# time since boot (us)
bool position			# trajectory_setpoint.position is controlled
bool velocity			# ... velocity
bool acceleration		# ... acceleration
bool attitude			# attitude setpoints (not supported by omnindt)
bool body_rate			# rate setpoints (not supported)
bool thrust_and_torque		# thrust and torque setpoints (not supported)
bool direct_actuator		# actuator outputs (not supported)
