# Measured state of the 5 arm joints (servo feedback), published by the arm driver (arm_sim in SITL).
# Joint order and signs as in ROMFS/urdf/ndt_arm.urdf: shoulder_yaw, shoulder_pitch, elbow_pitch,
# wrist_pitch, wrist_roll.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# time of the servo reading (us)
float32[5] position		# joint angle (rad)
float32[5] velocity		# joint rate (rad/s)
float32[5] effort		# joint torque (N m), NaN if the servo does not report it
