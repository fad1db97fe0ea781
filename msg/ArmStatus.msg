# State of the arm interaction controller (arm_controller), every control cycle.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# time of the inputs (us)
uint8 mode			# ArmSetpoint MODE_* being executed
uint8 phase			# PHASE_*
float32[3] ee_position		# probe tip position, arm base frame (m)
float32[4] ee_q			# probe tip orientation, arm base frame (w x y z)
float32 force_setpoint		# ramped F_D (N)
float32 contact_force		# lambda: measured force along the approach axis, > 0 pushing (N)
float32 force_error		# F_D - lambda (N)
float32 blend			# 0 = approach impedance, 1 = parallel law
float32 stiffness_estimate	# estimated contact stiffness (N/m)
float32 x_g			# arm centre of mass along body X (m)
float32[3] com_body		# arm centre of mass, body FRD (m)
float32[3] reaction_force	# wrench the arm exerts on the body incl. its weight: force, body FRD (N)
float32[3] reaction_torque	# ... torque about the body origin, body FRD (N m)
float32 sigma_min		# smallest singular value of the weighted task Jacobian
bool contact			# in contact (force above the contact threshold under force control)
bool contact_lost		# contact was lost after being made (latched until the next contact request)
uint8 retouches		# bounces off the surface at the first touch that were touched again in this contact request
bool aborted			# over-force abort latched
bool hold			# the command is held (see hold_reason)
uint8 hold_reason		# HOLD_*
uint8 PHASE_APPROACH = 0
uint8 PHASE_CONTACT = 1
uint8 PHASE_RETRACT = 2
uint8 HOLD_NONE = 0
uint8 HOLD_NOT_INITIALISED = 1	# no joint state yet
uint8 HOLD_FT_INVALID = 2	# F/T wrench stale, saturated, not finite, not tared or missing
uint8 HOLD_SETPOINT_INVALID = 3	# arm setpoint malformed or stale
uint8 HOLD_COMMANDED = 4	# MODE_HOLD
uint8 HOLD_OTHER = 5		# another reason rejected by the law (non-finite internal input)
