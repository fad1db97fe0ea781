# State of the NDT inspection state machine (ndt_mission), on every change and at 10 Hz.
uint64 timestamp		# time since boot (us)
uint8 phase			# PHASE_*
uint8 PHASE_IDLE = 0		# waiting for a start command (arm idle)
uint8 PHASE_HOME = 1		# arm to the home pose
uint8 PHASE_PRIME = 2		# the pump covers the probe tip with couplant gel (free air)
uint8 PHASE_TARE = 3		# F/T bias nulled (free air, gel on, arm still)
uint8 PHASE_APPROACH = 4	# impedance approach towards the surface, soft first contact
uint8 PHASE_CONTACT = 5		# force ramps to F_D, pushing seats the gel
uint8 PHASE_MEASURE = 6		# thickness samples collected
uint8 PHASE_RETRACT = 7		# force ramps down, arm leaves the surface
uint8 PHASE_ABORT = 8		# safe retract to HOME after an abort (see last_reason)
float32 progress		# 0..1 within the phase
uint32 point_id			# inspection point of the current (or last) cycle
uint16 cycle			# cycles started on this point
uint16 cycles_ok		# cycles that produced a valid measurement (since boot)
uint16 cycles_failed		# cycles that ended without one (since boot)
uint16 point_index		# sortie: index of the current point (0-based)
uint16 point_count		# sortie: points in the plan; 0 outside a sortie
uint16 points_done		# sortie: points measured or skipped so far
uint8 sortie_phase		# SORTIE_* (lib/sortie Sortie)
uint8 SORTIE_IDLE = 0		# no sortie (or none yet)
uint8 SORTIE_TAKEOFF = 1	# arming, taking off, switching to offboard
uint8 SORTIE_TRANSIT = 2	# flying to the point's standoff pose (or a re-seat offset)
uint8 SORTIE_SETTLE = 3		# holding still at the standoff pose
uint8 SORTIE_MEASURE = 4	# the NDT cycle on the point
uint8 SORTIE_RETURN = 5		# flying home
uint8 SORTIE_LAND = 6		# landing at home
uint8 SORTIE_DONE = 7		# ended by itself (complete, low battery, time budget, wind, aborted)
uint8 SORTIE_PILOT = 8		# ended by the pilot or a failsafe: the vehicle is theirs
uint16 reseats			# re-seat attempts in the current cycle
uint8 source			# SOURCE_* of the command that started the cycle
uint8 SOURCE_NONE = 0
uint8 SOURCE_RC = 1
uint8 SOURCE_COMMAND = 2	# vehicle_command (companion over DDS, ground station)
uint8 SOURCE_SHELL = 3
uint8 SOURCE_SORTIE = 4
uint8 last_reason		# REASON_* of the last abort or failed cycle
uint8 REASON_NONE = 0
uint8 REASON_CONTACT_LOST = 1
uint8 REASON_FORCE_LIMIT = 2
uint8 REASON_FT_STALE = 3
uint8 REASON_FT_SATURATED = 4
uint8 REASON_NO_READING = 5	# no valid reading after the timeout and the allowed re-seats
uint8 REASON_RC_LOSS = 6
uint8 REASON_VISION_LOSS = 7
uint8 REASON_BASE_DRIFT = 8
uint8 REASON_LOW_BATTERY = 9
uint8 REASON_PILOT_ABORT = 10
uint8 REASON_COMMAND_ABORT = 11	# vehicle_command or shell abort
uint8 REASON_ARM_FAULT = 12	# the arm controller holds or refused the setpoint
uint8 REASON_TARE_FAILED = 13
uint8 REASON_PUMP_FAILED = 14	# no gel (pump empty or not responding)
uint8 REASON_NOT_FLYING = 15	# start refused (or cycle ended): vehicle not hovering in a position mode
uint8 REASON_NO_CONTACT = 16	# APPROACH found no surface within NDT_APPR_DIST / NDT_APPR_TMO
bool active			# a cycle is running (any phase but IDLE)
