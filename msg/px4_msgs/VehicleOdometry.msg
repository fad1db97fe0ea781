# px4_msgs/msg/VehicleOdometry (release/1.15): pose, velocity and variances (REP 147 style).
uint64 timestamp		# (us)
uint64 timestamp_sample		# (us)
uint8 pose_frame		# 1 NED, 2 FRD
float32[3] position		# (m)
float32[4] q			# body FRD to pose frame (w, x, y, z)
uint8 velocity_frame		# 1 NED, 2 FRD, 3 body FRD
float32[3] velocity		# (m/s)
float32[3] angular_velocity	# body FRD (rad/s)
float32[3] position_variance	# (m^2)
float32[3] orientation_variance	# (rad^2)
float32[3] velocity_variance	# (m^2/s^2)
uint8 reset_counter
int8 quality
