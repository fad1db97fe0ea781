# State of the DDS bridge (dds_bridge), at 1 Hz: what it sends, what it receives and what it
# refused (by reason), and the companion time sync. `dds_bridge status` prints the same per topic.
uint64 timestamp		# time since boot (us)
uint8 domain_id
uint8 state			# STATE_*
uint8 STATE_STOPPED = 0
uint8 STATE_RUNNING = 1
uint8 STATE_FAILED = 2		# the participant could not be created (see the log)
uint16 publications		# topics sent (vehicle to companion)
uint16 subscriptions		# topics received (companion to vehicle)
uint16 matched_readers		# remote readers matched, all publications together
uint16 matched_writers		# remote writers matched, all subscriptions together
uint16 type_mismatches		# remote endpoints on our topics whose type hash differs from ours
uint64 samples_sent
uint32 write_errors
uint32 compute_time_us		# longest DataWriter::write() since start, wall clock (us): a blocking write shows here (the name is the project's for wall-clock fields, left out of lockstep digests)
uint64 samples_accepted		# inbound samples published to the bus
uint64 samples_rejected		# inbound samples refused, all reasons
uint32[16] rejects		# refused inbound samples by REJECT_* reason
uint8 REJECT_MALFORMED = 0	# did not deserialise (short, bad encapsulation, bool not 0/1)
uint8 REJECT_NOT_FINITE = 1	# Inf where a number is required, NaN where NaN has no meaning
uint8 REJECT_RANGE = 2		# a value outside its limits (DDS_SP_* parameters, unit quaternion, ...)
uint8 REJECT_FRAME = 3		# unknown or unsupported frame
uint8 REJECT_STALE = 4		# older than DDS_IN_STALE after time conversion
uint8 REJECT_FUTURE = 5		# newer than now + DDS_IN_FUTURE after time conversion
uint8 REJECT_NO_TIMESYNC = 6	# stamped with the companion clock but no time sync has converged
uint8 REJECT_UNSTAMPED = 7	# timestamp 0 where the sample time matters (odometry)
uint8 REJECT_RATE = 8		# above the topic's rate limit
uint8 REJECT_UNSUPPORTED = 9	# command or control mode omnindt does not accept over DDS
uint8 REJECT_WRONG_TARGET = 10	# vehicle_command for another system id (DDS_SYS_ID)
uint8 REJECT_NO_CONTROL_MODE = 11	# trajectory setpoint without a recent offboard_control_mode
uint8 REJECT_QUEUE_FULL = 12	# arrived faster than the bridge drains (never in normal use)
uint8 REJECT_TYPE_MISMATCH = 13	# from a writer whose type hash differs from ours
uint8 REJECT_REASON_COUNT = 14
bool timesync_converged		# a companion time sync is valid (inbound stamped samples accepted)
int64 timesync_offset_us	# companion minus vehicle clock (us)
uint32 timesync_rtt_us		# round trip of the last accepted exchange (us)
