# Commander details that vehicle_status does not carry, for flight_mode_manager and the log.
uint64 timestamp		# time since boot (us)
float32 home_z			# z at arming, NED (m)
float32 takeoff_z		# takeoff target z, NED (m)
uint32 mode_sequence		# changes with every nav_state change and every new takeoff target
uint32 arming_checks_failed	# same bits as vehicle_status.arming_checks_failed
uint64 rc_lost_since		# time the RC was declared lost (us), 0 if never
uint8 nav_state			# same as vehicle_status.nav_state (for a consistent pair)
uint8 user_intention
bool killed			# kill switch engaged
bool offboard_lost		# no recent offboard setpoint
bool estimate_lost		# local position stale or invalid
uint32 backoff_sequence		# a change moves flight_mode_manager's hold target by backoff_offset
float32[2] backoff_offset	# away from the wall, NED north and east (m)
float32 backoff_speed		# (m/s)
uint8 battery_level		# BatteryStatus BATTERY_WARNING_* as the commander judges it (latched in flight)
bool probe_on_wall		# the last fresh arm_status showed the probe pushing
