# px4_msgs/msg/VehicleAttitude (release/1.15).
uint64 timestamp		# (us)
uint64 timestamp_sample		# (us)
float32[4] q			# body FRD to NED (w, x, y, z)
float32[4] delta_q_reset
uint8 quat_reset_counter
