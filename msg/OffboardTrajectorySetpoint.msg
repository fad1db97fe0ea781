# Trajectory setpoint from outside the vehicle (a companion over DDS, a test), NED, same fields
# and semantics as trajectory_setpoint (NaN = not controlled). flight_mode_manager passes it on
# to trajectory_setpoint in offboard mode when it is sane (no Inf, something set); the
# commander's offboard mode needs one within COM_OF_LOSS_T.
uint64 timestamp		# time since boot (us)
float32[3] position		# (m)
float32[3] velocity		# (m/s)
float32[3] acceleration		# feed-forward (m/s^2)
float32[3] jerk			# (m/s^3), unused
float32 yaw			# (rad), NaN: keep
float32 yawspeed		# (rad/s)
