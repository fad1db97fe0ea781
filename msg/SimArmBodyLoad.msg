# SITL only (arm_sim -> simulator): how the simulated arm, probe contact and battery carriage act
# on the vehicle body, plus contact truth for scenario metrics. The arm and carriage weights act
# through the attached masses; force/torque are the non-gravity part (contact + link motion).
uint64 timestamp		# time since boot (us)
float32[3] force		# force on the body at the arm base (N), body FRD
float32[3] torque		# pure couple on the body (N m), body FRD
float32[3] point		# arm base (application point), body FRD (m)
float32 arm_mass		# (kg)
float32[3] arm_com		# arm centre of mass, body FRD (m)
float32[9] arm_inertia		# about the arm CoM, body axes, row-major (kg m^2)
float32 carriage_mass		# batteries on the carriage (kg)
float32[3] carriage_com		# carriage centre of mass, body FRD (m)
float32 carriage_position	# carriage position along body X (m)
float32[3] contact_force	# truth: surface on the probe tip, world NED (N)
float32 contact_normal_force	# truth: normal force magnitude (N)
float32[3] tip_position		# truth: probe tip, world NED (m)
float32[3] probe_axis		# truth: probe approach axis (out of the tip), world NED, unit
float32[3] surface_normal	# truth: outward normal of the contact plane, world NED, unit
float32 penetration		# truth: depth of the tip below the surface (m), 0 if free
bool in_contact			# truth: the tip touches the surface
bool surface_enabled		# the contact surface exists
