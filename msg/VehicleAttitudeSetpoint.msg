# Attitude setpoint. For a fully actuated vehicle the attitude is independent of the thrust
# direction: omni_control tracks q_d and produces thrust_body from the position loop.
uint64 timestamp		# time since boot (us)
float32 yaw_sp_move_rate	# (rad/s)
float32[4] q_d			# desired body FRD to NED, (w, x, y, z)
float32[3] thrust_body		# normalised thrust in body FRD (filled by the controller)
bool reset_integral
bool fw_control_yaw_wheel
