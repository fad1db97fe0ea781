# One ultrasonic A-scan (echo amplitude over time of flight) from the thickness gauge, for
# inspection records and echo-quality checks. About 1 KiB.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# time the pulse was fired (us)
float32 sample_interval		# time between amplitude samples (s)
float32 sound_velocity		# material sound velocity used by the gauge (m/s)
uint16 sample_count		# valid entries in amplitude
uint8 gain_db			# receiver gain (dB)
int16[496] amplitude		# echo amplitude, full scale = 32767
