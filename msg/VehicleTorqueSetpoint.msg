# Torque setpoint in body FRD, normalised as in PX4 (input of the tilt allocator).
# Normalisation (omnindt): xyz = M / (TA_MMAX_XY, TA_MMAX_XY, TA_MMAX_Z), M in newton-metres.
# Values beyond [-1, 1] are clamped by the allocator; NaN or Inf is rejected.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# timestamp of the data sample the setpoint was computed from (us)
float32[3] xyz			# torque about body FRD x, y, z, normalised [-1, 1]
