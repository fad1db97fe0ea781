# Which control loops are engaged (PX4 semantics), from the commander's mode.
uint64 timestamp		# time since boot (us)
bool flag_armed
bool flag_control_manual_enabled
bool flag_control_offboard_enabled
bool flag_control_position_enabled
bool flag_control_velocity_enabled
bool flag_control_altitude_enabled
bool flag_control_climb_rate_enabled
bool flag_control_acceleration_enabled
bool flag_control_attitude_enabled
bool flag_control_rates_enabled
bool flag_control_allocation_enabled
bool flag_control_termination_enabled
