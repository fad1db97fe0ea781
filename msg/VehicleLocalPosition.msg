# Local position estimate in NED (PX4 semantics, the fields omnindt fills).
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# time of the IMU sample the estimate is for (us)
bool xy_valid			# x, y usable for control
bool z_valid
bool v_xy_valid
bool v_z_valid
float32 x			# north (m)
float32 y			# east (m)
float32 z			# down (m)
uint8 xy_reset_counter
uint8 z_reset_counter
float32 vx			# (m/s)
float32 vy
float32 vz
float32 ax			# acceleration estimate (m/s^2)
float32 ay
float32 az
float32 heading			# yaw (rad)
bool dead_reckoning		# no aiding: position is propagated from the IMU only
float32 eph			# horizontal position error, 1 sigma (m)
float32 epv			# vertical position error (m)
float32 evh			# horizontal velocity error (m/s)
float32 evv			# vertical velocity error (m/s)
# TOPICS vehicle_local_position vehicle_local_position_groundtruth
