# Body rate setpoint (PX4 semantics).
uint64 timestamp		# time since boot (us)
float32 roll			# (rad/s)
float32 pitch
float32 yaw
float32[3] thrust_body		# normalised thrust in body FRD
bool reset_integral
