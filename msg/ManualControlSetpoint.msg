# RC sticks and switches (PX4 semantics). Sticks in [-1, 1]; throttle in [-1, 1] (centre = 0,
# hold altitude in position mode). aux channels carry the arm's phase switches.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# (us)
bool valid
uint8 SOURCE_UNKNOWN = 0
uint8 SOURCE_RC = 1
uint8 SOURCE_MAVLINK_0 = 2
uint8 data_source
float32 roll			# right stick, left-right: body y velocity in position mode
float32 pitch			# right stick, up-down: body x velocity
float32 yaw			# left stick, left-right: yaw rate
float32 throttle		# left stick, up-down: climb rate
float32 flaps
float32 aux1			# arm switch: -1 off, +1 run NDT sequence
float32 aux2			# mode switch: -1 position, 0 hold, +1 offboard
float32 aux3			# kill (emergency stop): +1 kill
float32 aux4
float32 aux5
float32 aux6
bool sticks_moving
uint8 arm_switch		# 0 unknown, 1 disarm, 2 arm
