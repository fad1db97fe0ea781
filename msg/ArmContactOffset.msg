# The vehicle's motion along the contact normal while the probe pushes on a surface, measured
# by the arm (measured joints, the contact force and k_hat: lib/arm ContactBaseOffset), not by
# the estimator: there omni_control flies on it instead of the estimate (OC_CONT_ARM).
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# the arm_joint_state sample it was computed from (us)
float32[3] axis			# body FRD unit approach axis (towards the surface), as external_wrench_feedforward.compliant_axis
float32 offset			# base displacement along axis since the contact loaded (m), + towards the surface
float32 rate			# its rate (m/s)
bool valid			# false: no reference (not pushing, not yet loaded, or bad input)
