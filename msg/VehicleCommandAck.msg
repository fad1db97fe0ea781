# Result of a vehicle_command (PX4 vehicle_command_ack semantics), from the module that handled it.
uint64 timestamp		# time since boot (us)
uint8 VEHICLE_CMD_RESULT_ACCEPTED = 0
uint8 VEHICLE_CMD_RESULT_TEMPORARILY_REJECTED = 1	# valid, but not now (busy, not hovering ...)
uint8 VEHICLE_CMD_RESULT_DENIED = 2			# invalid parameters
uint8 VEHICLE_CMD_RESULT_UNSUPPORTED = 3
uint8 VEHICLE_CMD_RESULT_FAILED = 4
uint8 VEHICLE_CMD_RESULT_IN_PROGRESS = 5
uint8 VEHICLE_CMD_RESULT_CANCELLED = 6
uint32 command			# the command's VEHICLE_CMD_*
uint8 result			# VEHICLE_CMD_RESULT_*
uint8 result_param1		# progress (IN_PROGRESS) or a reason code of the handling module
int32 result_param2		# additional information (ndt_mission: NdtMissionStatus REASON_* of a refusal)
uint8 target_system		# the command's source_system
uint16 target_component		# the command's source_component
bool from_external		# true if the command came from DDS or another process
uint8 ORB_QUEUE_LENGTH = 4
