# px4_msgs/msg/TimesyncStatus (release/1.15): clock offset between a companion and the vehicle.
uint64 timestamp		# (us)
uint8 source_protocol		# 2: DDS
uint64 remote_timestamp		# (us, companion clock)
int64 observed_offset		# (us)
int64 estimated_offset		# (us)
uint32 round_trip_time		# (us)
