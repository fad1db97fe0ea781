# Detected failures (subset of PX4's failure_detector_status). Two publishers, each copying the
# other's latest field: rotors from the rotor detector (in SITL the fault injector, a perfect
# one), tilt servos from tilt_allocator's servo monitor (feedback against the commanded
# response). The tilt allocator excludes failed rotors and holds failed servos.
uint64 timestamp		# time since boot (us)
bool fd_roll
bool fd_pitch
bool fd_alt
bool fd_ext
bool fd_arm_escs
bool fd_battery
bool fd_imbalanced_prop
bool fd_motor			# at least one motor failed
float32 imbalanced_prop_metric
uint16 motor_failure_mask	# bit i: motor i failed
uint8 servo_failure_mask	# bit j: tilt servo j failed (does not follow its command, or its feedback fell silent)
