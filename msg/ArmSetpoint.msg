# What the arm should do, from the mission / pilot to arm_controller. The desired end-effector
# (probe tip) pose is in the arm base frame (x forward, y right, z down at identity mount); its
# x axis is the approach axis (out of the probe tip, towards the surface).
uint64 timestamp		# time since boot (us)
uint8 mode			# MODE_*
float32[3] position		# desired probe tip position, arm base frame (m)
float32[4] q			# desired probe tip orientation, arm base frame (Hamilton w x y z)
float32 force			# desired contact force along the approach axis (N), >= 0, used in MODE_CONTACT
uint8 MODE_IDLE = 0		# no command: the controller stays synchronised to the measured joints
uint8 MODE_HOME = 1		# impedance to the home pose (ARM_HOME_Q*), force control off
uint8 MODE_APPROACH = 2		# impedance to the pose in all six directions, force feedback
uint8 MODE_CONTACT = 3		# parallel force-impedance law: force along x, impedance in the others
uint8 MODE_RETRACT = 4		# the force setpoint ramps down, then impedance to the pose
uint8 MODE_HOLD = 5		# keep the last joint command
