# px4_msgs/msg/VehicleCommandAck (release/1.15): the result of a vehicle_command.
uint64 timestamp		# (us)
uint32 command
uint8 result			# 0 accepted, 1 temporarily rejected, 2 denied, 3 unsupported, 4 failed, 5 in progress, 6 cancelled
uint8 result_param1
int32 result_param2
uint8 target_system
uint16 target_component
bool from_external
