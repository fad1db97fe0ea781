# Battery carriage command from battery_balancer: x_batt = x0 + K (x_g - x_g,ref), stroke and
# speed limited, plus the centre-of-mass gravity torque left over (also published as an
# external_wrench_feedforward instance).
uint64 timestamp		# time since boot (us)
float32 position_setpoint	# carriage position along body X, rate limited (m)
float32 target			# unlimited x0 + K (x_g - x_g,ref) (m)
float32 x_g			# arm centre of mass along body X used (m)
float32[3] residual_torque	# gravity torque of arm + carriage offsets about the body origin, body FRD (N m)
float32 residual_moment		# first moment along X left over (kg m)
bool stroke_limited		# the target is outside the stroke
bool speed_limited		# the setpoint is moving at the speed limit
bool hold			# input rejected (stale arm status or non-finite): setpoint held
