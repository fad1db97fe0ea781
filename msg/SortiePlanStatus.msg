# The vehicle's answer to a plan upload over DDS (ndt_mission, lib/sortie/PlanAssembler.hpp), on every
# change and at 1 Hz while an upload is under way: rt/fmu/out/sortie_plan_status. A refused plan
# carries the reason and, for a plan that does not read, the error naming its line.
# A companion starts an accepted plan with vehicle_command DO_NDT, param1 = NDT_ACTION_SORTIE_START,
# param2 = upload_id (NaN: the accepted plan), and ends a sortie with NDT_ACTION_SORTIE_ABORT.
uint64 timestamp		# time since boot (us)
uint32 upload_id		# the upload this is about (0: none yet)
uint8 state			# STATE_*
uint8 STATE_NONE = 0		# no upload yet
uint8 STATE_RECEIVING = 1	# pieces arriving
uint8 STATE_ACCEPTED = 2	# read and valid: the plan a SORTIE_START flies
uint8 STATE_REFUSED = 3		# see refusal and error
uint8 STATE_STARTED = 4		# the accepted plan is flying (progress on ndt_mission_status)
uint8 refusal			# REFUSAL_* (STATE_REFUSED; also why a SORTIE_START was refused)
uint8 REFUSAL_NONE = 0
uint8 REFUSAL_BAD_CHUNK = 1	# a piece that contradicts the upload (sizes, counts, CRC, index)
uint8 REFUSAL_OVERSIZE = 2	# total_size above MAX_TOTAL_SIZE
uint8 REFUSAL_TIMEOUT = 3	# pieces missing after the upload timeout
uint8 REFUSAL_CRC = 4		# the whole text does not match its CRC-32
uint8 REFUSAL_REPLACED = 5	# a new upload_id arrived before this one was complete
uint8 REFUSAL_INVALID = 6	# the text is not a valid plan (error: file:line:column: what)
uint8 REFUSAL_BUSY = 7		# a sortie is flying: a plan is accepted only on the ground, between sorties
uint8 REFUSAL_NOT_ACCEPTED = 8	# SORTIE_START without an accepted plan (or for another upload)
uint8 REFUSAL_START_FAILED = 9	# the sortie refused to start (error says why)
uint16 chunks_received		# distinct pieces received
uint16 chunk_count		# pieces expected
uint16 first_missing		# the lowest piece not received yet (chunk_count when none)
uint16 point_count		# points of the accepted plan
char[64] name			# the accepted plan's name
char[200] error			# why it was refused (the plan's line for REFUSAL_INVALID), NUL-terminated
uint8 NDT_ACTION_SORTIE_START = 4	# vehicle_command DO_NDT param1: fly the accepted plan
uint8 NDT_ACTION_SORTIE_ABORT = 5	# vehicle_command DO_NDT param1: end the sortie (home and land)
uint8 ORB_QUEUE_LENGTH = 4
