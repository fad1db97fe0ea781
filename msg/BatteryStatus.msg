# Battery state (PX4 battery_status, the fields omnindt uses). Published by the battery driver or,
# in SITL, the simulator; read by ndt_mission (low battery ends a cycle).
uint64 timestamp		# time since boot (us)
bool connected			# a battery is connected
float32 voltage_v		# battery voltage (V), 0 if unknown
float32 current_a		# battery current (A), -1 if unknown
float32 discharged_mah		# charge drawn since start (mAh), -1 if unknown
float32 remaining		# remaining capacity [0, 1]; NaN if unknown
uint8 warning			# BATTERY_WARNING_*
uint8 BATTERY_WARNING_NONE = 0
uint8 BATTERY_WARNING_LOW = 1		# return soon
uint8 BATTERY_WARNING_CRITICAL = 2	# land now
uint8 BATTERY_WARNING_EMERGENCY = 3	# immediate landing
uint8 BATTERY_WARNING_FAILED = 4	# battery failure
