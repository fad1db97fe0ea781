# Collective thrust setpoint in body FRD, normalised as in PX4 (input of the tilt allocator).
# Normalisation (omnindt): xyz = F / TA_FMAX, with F in newtons and TA_FMAX the allocator's
# parameter, so 1.0 is TA_FMAX newtons along that axis. Hover is z = -m g / TA_FMAX. A fully
# actuated frame may command x and y directly (no body tilt needed).
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# timestamp of the data sample the setpoint was computed from (us)
float32[3] xyz			# thrust along body FRD x, y, z, normalised [-1, 1]
