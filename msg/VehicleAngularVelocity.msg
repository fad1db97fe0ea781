# Body rates, bias-corrected (PX4 semantics).
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# (us)
float32[3] xyz			# body FRD (rad/s)
float32[3] xyz_derivative	# (rad/s^2)
