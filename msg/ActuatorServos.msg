# Servo commands (PX4 semantics), output of the tilt allocator: one per tilt unit.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# timestamp of the data the control was computed from (us)
uint8 NUM_CONTROLS = 8
float32[8] control		# [-1, 1] over each servo's angle range (TA_SRV_MIN..TA_SRV_MAX); NaN = unused
