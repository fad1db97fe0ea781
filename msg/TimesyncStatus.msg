# Clock offset between a companion and the vehicle (PX4 semantics), published by dds_bridge after
# every time-sync exchange (see Timesync.msg). vehicle time = companion time - estimated_offset.
uint64 timestamp		# time since boot (us)
uint8 SOURCE_PROTOCOL_UNKNOWN = 0
uint8 SOURCE_PROTOCOL_MAVLINK = 1
uint8 SOURCE_PROTOCOL_DDS = 2
uint8 source_protocol		# SOURCE_PROTOCOL_*
uint64 remote_timestamp		# companion clock when the companion sent the request of this exchange (us)
int64 observed_offset		# companion minus vehicle clock from this exchange alone (us)
int64 estimated_offset		# filtered companion minus vehicle clock (us)
uint32 round_trip_time		# round trip of this exchange, without the vehicle's processing time (us)
