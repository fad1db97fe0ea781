# Trajectory setpoint in NED (PX4 semantics). NaN means "not controlled" for that component;
# the controller follows position where set, else velocity, and adds acceleration feed-forward.
uint64 timestamp		# time since boot (us)
float32[3] position		# (m)
float32[3] velocity		# (m/s)
float32[3] acceleration		# feed-forward (m/s^2)
float32[3] jerk			# (m/s^3), unused
float32 yaw			# (rad), NaN: keep
float32 yawspeed		# (rad/s)
