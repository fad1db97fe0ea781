# Process load, published by load_mon.
uint64 timestamp	# time since boot (us)
float32 load		# fraction of one core used by this process over the last interval, [0, ncores]
float32 ram_usage	# resident memory of the process (MiB)
float32 sim_speed	# simulated seconds per wall second over the last interval (1 on real time)
