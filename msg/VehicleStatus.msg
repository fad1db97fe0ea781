# Vehicle state published by the commander (PX4 semantics, the fields omnindt uses).
uint64 timestamp		# time since boot (us)
uint64 armed_time		# arming time (us), 0 if disarmed
uint64 takeoff_time		# (us)
uint8 ARMING_STATE_DISARMED = 1
uint8 ARMING_STATE_ARMED = 2
uint8 arming_state
uint8 NAVIGATION_STATE_MANUAL = 0
uint8 NAVIGATION_STATE_POSCTL = 2
uint8 NAVIGATION_STATE_AUTO_LOITER = 4
uint8 NAVIGATION_STATE_DESCEND = 12
uint8 NAVIGATION_STATE_OFFBOARD = 14
uint8 NAVIGATION_STATE_AUTO_TAKEOFF = 17
uint8 NAVIGATION_STATE_AUTO_LAND = 18
uint8 nav_state
uint8 nav_state_user_intention	# what the pilot selected (before failsafes)
uint8 FAILURE_NONE = 0
uint8 FAILURE_RC_LOST = 1
uint8 FAILURE_VISION_LOST = 2
uint8 FAILURE_ESTIMATE = 4
uint8 FAILURE_ACTUATOR = 8
uint8 failure_detector_status	# bitset of FAILURE_*
bool failsafe			# a failsafe overrides the pilot's mode
bool rc_signal_lost
bool vision_lost
bool pre_flight_checks_pass
bool landed
uint32 arming_checks_failed	# bitset, see commander's ARMING_CHECK_* (0: all pass)
