# One measurement record (ndt_mission, when MEASURE completes or the cycle fails). A failed
# record never carries a thickness (NaN). Also written as one JSON line to the inspection report.
uint64 timestamp		# time since boot (us)
uint64 timestamp_start		# measurement window start (us)
uint64 timestamp_end		# measurement window end (us)
uint32 point_id			# inspection point
uint16 cycle			# cycle on this point (1-based)
uint8 status			# STATUS_*
uint8 STATUS_OK = 0
uint8 STATUS_FAILED = 1
uint8 reason			# ndt_mission_status REASON_* when failed
float32 thickness_mean		# mm, NaN when failed
float32 thickness_std		# mm
float32 thickness_min		# mm
float32 thickness_max		# mm
uint16 sample_count		# valid samples in the window
uint16 no_reading_count		# no-reading packets in the window
uint8 echo_count		# echo count of the samples (minimum over the window)
float32 velocity		# material sound velocity used (m/s)
float32 force_setpoint		# F_D (N)
float32 force_mean		# contact force along the approach axis in the window (N)
float32 force_std		# (N)
float32 alignment_error		# angle between the probe axis and the surface normal (deg)
float32[3] ee_position		# probe tip, world NED (m)
float32[4] ee_q			# probe tip orientation, world NED (w x y z)
float32[3] base_position	# vehicle position, NED (m)
float32[4] base_q		# vehicle attitude (w x y z)
uint8 ORB_QUEUE_LENGTH = 4
