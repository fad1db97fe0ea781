# What the tilt allocator achieved, per cycle. Wrenches are body FRD, SI units:
# [Fx Fy Fz (N), Mx My Mz (N m)]. Upstream controllers use wrench_unallocated for anti-windup.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# timestamp of the setpoint that was allocated (us)
float32[6] wrench_setpoint	# requested wrench (N, N m)
float32[6] wrench_achieved	# wrench the commanded actuators produce (N, N m)
float32[6] wrench_unallocated	# setpoint - achieved (N, N m)
float32[8] unit_thrust		# per tilt unit: total thrust of the unit (N)
float32[8] unit_angle		# per tilt unit: commanded tilt angle (rad), 0 = thrust along body -Z
float32[12] rotor_thrust	# per rotor: commanded thrust (N)
float32 compute_time_us		# wall time of the allocation (us)
uint32 rejected_count		# setpoints rejected since start (NaN, Inf)
uint16 motor_saturated_upper	# bit i: rotor i at its maximum thrust
uint16 motor_saturated_lower	# bit i: rotor i at its minimum thrust
uint16 failed_rotor_mask	# bit i: rotor i reported failed and excluded
uint8 servo_saturated_angle	# bit j: unit j at its angle limit
uint8 servo_saturated_rate	# bit j: unit j at its rate limit
uint8 unit_count		# tilt units in use
bool torque_achieved		# the torque part of the setpoint was met
bool force_achieved		# the force part of the setpoint was met
bool setpoint_rejected		# the last setpoint was rejected; outputs are the last valid ones
uint8 servo_failed_mask		# bit j: unit j's servo failed: held at its measured angle (stuck) or reported (silent)
uint8 servo_silent_mask		# bit j: unit j's feedback fell silent (part of servo_failed_mask)
float32[8] servo_angle_error	# per unit: measured - expected angle of the last feedback sample (rad); NaN without feedback
