# Collective thrust setpoint in body FRD, normalised as in PX4 (input of the tilt allocator).
# Normalisation (omnindt): each axis has its own scale, because an omnidirectional frame has
# different authority per axis: xyz = (Fx / TA_FMAX_XY, Fy / TA_FMAX_XY, Fz / TA_FMAX_Z), F in
# newtons. Hover is z = -m g / TA_FMAX_Z. A fully actuated frame commands x and y directly (no
# body tilt needed). Values beyond [-1, 1] are clamped by the allocator; NaN or Inf is rejected.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# timestamp of the data sample the setpoint was computed from (us)
float32[3] xyz			# thrust along body FRD x, y, z, normalised [-1, 1]
