# Measured tilt-servo angles (smart servos, or an encoder on the tilt shaft), one per tilt unit.
# In SITL the simulator publishes it from the plant's output-side angle (after lag, rate limit,
# backlash or a seizure) with noise, quantisation and a delay (SIM_SRV_FB_*). The tilt
# allocator's servo monitor compares it with the response its commands should produce.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# when the angles were measured (us)
uint8 NUM_CONTROLS = 8
float32[8] angle		# measured tilt angle (rad), same convention as tilt_allocator_status.unit_angle; NaN = no feedback
