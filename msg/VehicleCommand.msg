# A command to the vehicle (PX4 semantics; MAVLink command ids). Queued so that a burst of
# commands from the shell, RC or DDS is not lost.
uint64 timestamp		# time since boot (us)
float32 param1			# command parameter 1 (meaning depends on command)
float32 param2
float32 param3
float32 param4
float64 param5			# e.g. latitude or local x
float64 param6			# e.g. longitude or local y
float32 param7			# e.g. altitude or local z
uint32 command			# VEHICLE_CMD_*
uint8 target_system
uint8 target_component
uint8 source_system
uint16 source_component
uint8 confirmation		# 0: first transmission, increases on resend
bool from_external		# true if received from DDS or another process

uint16 VEHICLE_CMD_NAV_LAND = 21
uint16 VEHICLE_CMD_NAV_TAKEOFF = 22
uint16 VEHICLE_CMD_DO_SET_MODE = 176
uint16 VEHICLE_CMD_COMPONENT_ARM_DISARM = 400
uint16 VEHICLE_CMD_PREFLIGHT_CALIBRATION = 241
uint16 VEHICLE_CMD_DO_NDT = 31010	# omnindt (MAV_CMD_USER_1): param1 = NDT_ACTION_*, param2 = point id (< 0: keep)
uint8 NDT_ACTION_START = 1	# start a measurement cycle (from IDLE)
uint8 NDT_ACTION_NEXT = 2	# another cycle on the same point / continue a paused sortie
uint8 NDT_ACTION_ABORT = 3	# abort: safe retract to HOME

uint8 ORB_QUEUE_LENGTH = 8
