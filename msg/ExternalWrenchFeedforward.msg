# A wrench acting on the body that the flight controller should cancel by feed-forward
# (the arm's reaction while it pushes, the residual centre-of-mass torque of the balancer).
# Body FRD about the body origin, SI units. Several publishers use separate instances.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# (us)
float32[3] force		# force on the body (N), body FRD
float32[3] torque		# torque on the body about its origin (N m), body FRD
float32[3] compliant_axis	# body FRD unit vector along which the base should yield (a contact normal), zero: none
bool valid			# false: ignore (publisher stopped or lost its inputs)
