# NTP-style time sync between a companion and the vehicle over DDS (four timestamps). The
# companion sends timesync_request (client_send = its clock, and the client_receive time of the
# previous reply so the vehicle can estimate the offset too); dds_bridge answers on timesync_reply
# with the request echoed and its own receive and send times, and publishes timesync_status.
# offset = ((server_receive - client_send) + (server_send - client_receive)) / 2 = vehicle - companion.
uint64 timestamp		# time of publication, sender's clock (us)
uint32 client_id		# chosen at random by the companion: a new id restarts the estimate
uint32 seq			# request number, echoed in the reply
uint64 client_send		# t0: companion clock when the request was sent (us)
uint64 server_receive		# t1: vehicle clock when the request arrived (us); 0 in a request
uint64 server_send		# t2: vehicle clock when the reply was sent (us); 0 in a request
uint32 previous_seq		# request: the seq whose reply previous_client_receive belongs to
uint64 previous_client_receive	# request: t3 of that reply, companion clock (us); 0 if none
# TOPICS timesync_request timesync_reply
