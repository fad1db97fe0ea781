# Horizontal wind at the vehicle, world NED (PX4 wind, the fields omnindt uses). `wind`: the
# drag-model estimate (modules/wind_estimator, ~10 Hz); `wind_groundtruth`: the simulator's
# wind (SITL only, for scenario metrics). The estimate comes from the external specific force
# (accelerometer - rotor force - the arm's feed-forward) through the inverted body drag model.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# time of the data the estimate is from (us)
float32 windspeed_north		# wind towards north (air moving north) (m/s); NaN if not estimated
float32 windspeed_east		# wind towards east (m/s); NaN if not estimated
float32 variance_north		# error variance of windspeed_north ((m/s)^2)
float32 variance_east		# error variance of windspeed_east ((m/s)^2)
uint8 source			# SOURCE_*
bool frozen			# the estimate is held (probe loaded, on the ground): its variance grows
float32[2] drag_innov		# last drag measurement of the wind - the estimate before it, north east (m/s)
uint8 SOURCE_NONE = 0		# not estimated (no fit since boot)
uint8 SOURCE_DRAG = 1		# multirotor drag model (EKF2_BCOEF_X/Y, EKF2_MCOEF)
uint8 SOURCE_TRUTH = 2		# simulator ground truth
# TOPICS wind wind_groundtruth
