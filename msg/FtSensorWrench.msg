# Compensated F/T wrench from ft_sensor: what the environment exerts on the tool,
# compensated = raw - bias - (W_g(now) - W_g(tare)), low-passed and deadbanded. F/T frame.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# time of the raw sample (us)
float32[3] force		# (N), F/T frame; pressing the probe onto a surface gives force[0] < 0
float32[3] torque		# about the F/T origin (N m), F/T frame
bool valid			# fresh, finite, not saturated and tared: usable by the controller
bool stale			# no raw sample for longer than FTS_STALE_MS
bool saturated			# a raw channel beyond its FTS_SAT_* limit
bool not_finite			# a raw channel NaN/Inf
bool tared			# a tare has been completed
uint8 tare_state		# TARE_*
uint32 tare_command_id		# ft_sensor_command id of the last tare started from the bus (0: none)
uint8 TARE_IDLE = 0
uint8 TARE_COLLECTING = 1
uint8 TARE_DONE = 2
uint8 TARE_REFUSED_MOVING = 3	# the arm moved during the tare: refused
uint8 TARE_REFUSED_NOISY = 4	# the wrench varied during the tare: refused
