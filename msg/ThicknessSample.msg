# One packet from the ultrasonic thickness gauge, as parsed by the echometer driver (one
# publication per packet, reading or no-reading). Scaled from the gauge's reference sound
# velocity to the material's: thickness = raw * velocity / reference velocity.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# arrival time of the packet's last byte (us)
float32 thickness		# wall thickness at the material velocity (mm); NaN when valid is false
float32 thickness_raw		# the gauge's value at its reference velocity (mm); NaN if no reading
float32 velocity		# material sound velocity used for the scaling (m/s)
float32 resolution		# reading resolution from the status byte (mm): 0.05 high, 0.1 low
uint8 echo_count		# back-wall echoes the gauge used (0..3)
uint8 raw_status		# the STATUS byte as received
bool valid			# a reading in mm (not a no-reading packet, not inches)
uint32 packet_count		# packets parsed since the driver started
uint32 no_reading_count		# no-reading packets since start
uint32 error_count		# framing errors since start (bytes skipped to resynchronise, bad packets)
uint8 ORB_QUEUE_LENGTH = 4
