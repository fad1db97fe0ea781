# Couplant gel pump: the command (couplant_pump, from ndt_mission) and the pump's state
# (couplant_pump_status, from the pump driver or, in SITL, the simulated gauge and pump).
uint64 timestamp		# time since boot (us)
uint32 command_id		# increases with every new run command (status: the last one acted on)
bool run			# command: start a dose / status: the pump is running
float32 duration		# command: how long to run (s) / status: time run for the last command (s)
float32 gel_remaining		# status: couplant left in the reservoir (ml); NaN if unknown
uint16 doses			# status: doses dispensed since start
bool empty			# status: reservoir empty, a run command dispenses nothing
# TOPICS couplant_pump couplant_pump_status
