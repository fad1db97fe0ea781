# Vehicle state published by the commander (PX4 semantics, the fields omnindt uses).
uint64 timestamp		# time since boot (us)
uint64 armed_time		# arming time (us), 0 if disarmed
uint64 takeoff_time		# (us)
uint8 ARMING_STATE_DISARMED = 1
uint8 ARMING_STATE_ARMED = 2
uint8 arming_state
uint8 NAVIGATION_STATE_MANUAL = 0
uint8 NAVIGATION_STATE_ALTCTL = 1	# failsafe only: level, constant height, no position (waiting for the arm)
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
uint8 FAILURE_ACTUATOR = 8	# controller or allocator silent, a rotor or a tilt servo failed
uint8 FAILURE_ARM_CHAIN = 16	# arm_status or the F/T wrench silent while the probe was on the wall
uint8 FAILURE_BATTERY = 32	# battery critical or below
uint8 failure_detector_status	# bitset of FAILURE_*
bool failsafe			# a failsafe overrides the pilot's mode
bool rc_signal_lost
bool vision_lost
bool pre_flight_checks_pass
bool landed
uint32 arming_checks_failed	# bitset, see commander's ARMING_CHECK_* (0: all pass)
uint8 failsafe_cause		# why the failsafe overrides the pilot (FAILSAFE_CAUSE_*), 0 without one
uint8 FAILSAFE_CAUSE_NONE = 0
uint8 FAILSAFE_CAUSE_VISION = 1		# vision or the position estimate lost: descend (after the arm is off the wall)
uint8 FAILSAFE_CAUSE_RC = 2		# RC lost: hold, then land
uint8 FAILSAFE_CAUSE_OFFBOARD = 3	# offboard setpoints lost: hold
uint8 FAILSAFE_CAUSE_ARM_CHAIN = 4	# arm_status or F/T silent with the probe on the wall: back off, hold
uint8 FAILSAFE_CAUSE_WALL_FORCE = 5	# the NDT cycle aborted for over-force: back off, hold
uint8 FAILSAFE_CAUSE_BATTERY_CRITICAL = 6	# land once the arm is off the wall
uint8 FAILSAFE_CAUSE_BATTERY_EMERGENCY = 7	# land now
uint8 FAILSAFE_CAUSE_SERVO = 8		# a tilt servo failed: NDT cycle aborted, back off, land (after the arm is off the wall)
