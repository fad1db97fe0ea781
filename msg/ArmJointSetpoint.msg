# Joint position commands of the 5 arm servos, published by arm_controller (within the joint limits).
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# time of the inputs the command was computed from (us)
float32[5] position		# joint angle setpoint (rad)
float32[5] velocity		# joint rate of the command (rad/s), feed-forward for the servo
