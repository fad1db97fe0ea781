# A command to ft_sensor from another module (ndt_mission); `ft_sensor tare` in the shell does the
# same. The outcome is in ft_sensor_wrench: tare_command_id echoes command_id, tare_state the result.
uint64 timestamp		# time since boot (us)
uint32 command_id		# increases with every new command (0 is never used)
uint8 command			# COMMAND_*
uint8 COMMAND_TARE = 1		# average FTS_TARE_N still samples as the new bias (refused while moving)
