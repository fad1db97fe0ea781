# px4_msgs/msg/TrajectorySetpoint (release/1.15): NED, NaN = not controlled.
uint64 timestamp		# (us)
float32[3] position		# (m)
float32[3] velocity		# (m/s)
float32[3] acceleration		# (m/s^2)
float32[3] jerk			# (m/s^3)
float32 yaw			# (rad)
float32 yawspeed		# (rad/s)
