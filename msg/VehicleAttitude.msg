# Attitude estimate (PX4 semantics).
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# time of the IMU sample the estimate is for (us)
float32[4] q			# body FRD to NED, (w, x, y, z)
float32[4] delta_q_reset	# rotation applied at the last reset
uint8 quat_reset_counter
# TOPICS vehicle_attitude vehicle_attitude_groundtruth
