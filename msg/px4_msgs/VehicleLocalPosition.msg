# px4_msgs/msg/VehicleLocalPosition (release/1.15): local position estimate, NED.
uint64 timestamp		# (us)
uint64 timestamp_sample		# (us)
bool xy_valid
bool z_valid
bool v_xy_valid
bool v_z_valid
float32 x			# (m)
float32 y
float32 z
float32[2] delta_xy		# position shift at the last reset (m)
uint8 xy_reset_counter
float32 delta_z
uint8 z_reset_counter
float32 vx			# (m/s)
float32 vy
float32 vz
float32 z_deriv			# down position derivative (m/s)
float32[2] delta_vxy		# velocity shift at the last reset (m/s)
uint8 vxy_reset_counter
float32 delta_vz
uint8 vz_reset_counter
float32 ax			# (m/s^2)
float32 ay
float32 az
float32 heading			# (rad)
float32 heading_var
float32 unaided_heading
float32 delta_heading
uint8 heading_reset_counter
bool heading_good_for_control
float32 tilt_var
bool xy_global
bool z_global
uint64 ref_timestamp		# (us)
float64 ref_lat			# (deg)
float64 ref_lon			# (deg)
float32 ref_alt			# (m)
float32 dist_bottom		# (m)
bool dist_bottom_valid
uint8 dist_bottom_sensor_bitfield
float32 eph			# (m)
float32 epv
float32 evh			# (m/s)
float32 evv
bool dead_reckoning
float32 vxy_max			# (m/s), 0: no limit
float32 vz_max
float32 hagl_min		# (m)
float32 hagl_max
