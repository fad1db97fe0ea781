# px4_msgs/msg/VehicleStatus (release/1.15): the commander's state.
uint64 timestamp		# (us)
uint64 armed_time		# (us)
uint64 takeoff_time		# (us)
uint8 arming_state		# 1 disarmed, 2 armed
uint8 latest_arming_reason
uint8 latest_disarming_reason
uint64 nav_state_timestamp	# (us)
uint8 nav_state_user_intention
uint8 nav_state			# NAVIGATION_STATE_* (2 position, 4 hold, 12 descend, 14 offboard, 17 takeoff, 18 land)
uint8 executor_in_charge
uint32 valid_nav_states_mask
uint32 can_set_nav_states_mask
uint16 failure_detector_status	# PX4's FAILURE_* bits (roll, pitch, alt, ext, esc, ...)
uint8 hil_state
uint8 vehicle_type		# 1 rotary wing
bool failsafe
bool failsafe_and_user_took_over
uint8 failsafe_defer_state
bool gcs_connection_lost
uint8 gcs_connection_lost_counter
bool high_latency_data_link_lost
bool is_vtol
bool is_vtol_tailsitter
bool in_transition_mode
bool in_transition_to_fw
uint8 system_type		# MAV_TYPE
uint8 system_id
uint8 component_id
bool safety_button_available
bool safety_off
bool power_input_valid
bool usb_connected
bool open_drone_id_system_present
bool open_drone_id_system_healthy
bool parachute_system_present
bool parachute_system_healthy
bool avoidance_system_required
bool avoidance_system_valid
bool rc_calibration_in_progress
bool calibration_enabled
bool pre_flight_checks_pass
