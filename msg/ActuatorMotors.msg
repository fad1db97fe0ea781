# Motor commands (PX4 semantics), output of the tilt allocator.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# timestamp of the data the control was computed from (us)
uint16 reversible_flags		# bitset of motors that are reversible (none on omnindt)
uint8 ACTUATOR_FUNCTION_MOTOR1 = 101
uint8 NUM_CONTROLS = 12
float32[12] control		# [0, 1] thrust-linear: 1 = maximum thrust of the rotor. NaN = stopped (disarmed or failed)
