# Detected failures (subset of PX4's failure_detector_status). In SITL the fault injector
# publishes it; the tilt allocator excludes failed rotors.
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
