# One piece of an inspection plan's text (the YAML a user passes to `ndt_mission sortie`), sent by a
# companion over DDS (rt/fmu/in/sortie_plan_chunk, build/bin/dds_plan_upload). ndt_mission puts the
# pieces together (lib/sortie/PlanAssembler.hpp), checks the CRC, reads and validates the plan as
# the shell does and answers on sortie_plan_status. Pieces may arrive in any order and twice; a new
# upload_id replaces an unfinished upload.
uint64 timestamp	# companion time of sending (us); 0: unstamped (stamped on arrival)
uint32 upload_id	# chosen by the companion, not 0, a new one for every upload
uint16 chunk_index	# 0 .. chunk_count - 1
uint16 chunk_count	# pieces of the whole text: ceil(total_size / DATA_SIZE)
uint32 total_size	# bytes of the whole text, 1 .. MAX_TOTAL_SIZE
uint32 crc32		# CRC-32 of the whole text (IEEE 802.3, as zlib's crc32 and Python's zlib.crc32)
uint16 length		# bytes of data used: DATA_SIZE except in the last piece
uint8[192] data		# the text from byte chunk_index * DATA_SIZE on
uint16 DATA_SIZE = 192
uint32 MAX_TOTAL_SIZE = 65536	# bytes: a plan of a few hundred points
uint8 ORB_QUEUE_LENGTH = 32
