# Estimator health (modules/estimator): vision fusion innovations and gates, loss and validity
# timers, reset counters and rejected-input counts. Published with every estimate (IMU rate).
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# IMU sample the estimate is for (us)
uint64 fusion_horizon_us	# time of the delayed fusion horizon (us)

float32[3] ev_pos_innov		# vision position - prediction at the sample time, NED (m)
float32[3] ev_pos_innov_var	# innovation variance (m^2)
float32[3] ev_att_innov		# vision attitude error as a rotation vector, NED (rad)
float32[3] ev_att_innov_var	# (rad^2)
float32[3] ev_vel_innov		# NED (m/s)
float32[3] ev_vel_innov_var	# (m^2/s^2)
float32 ev_pos_test_ratio	# largest axis innov^2 / (gate^2 var); > 1: rejected
float32 ev_att_test_ratio
float32 ev_vel_test_ratio

uint64 time_since_ev_fused_us	# now - timestamp_sample of the last fused vision sample (us)
uint32 ev_delay_us		# arrival latency of the last accepted vision sample (us)
bool aligned			# position and heading taken from vision at least once
bool vision_lost		# nothing fused for EKF_EV_LOST_T
bool dead_reckoning		# output propagated from the IMU only

uint32 ev_fused_count
uint32 ev_pos_rejected_count	# rejected by the position gate
uint32 ev_att_rejected_count
uint32 ev_vel_rejected_count
uint32 ev_too_old_count		# older than the fusion horizon, out of order or from the future
uint32 ev_nonfinite_count	# vision samples with non-finite or malformed groups (skipped)
uint32 ev_frame_rejected_count	# unknown pose or velocity frame
uint32 imu_rejected_count	# IMU samples with non-finite values or a bad dt (skipped)
uint32 numerical_reset_count	# filter restarted after a non-finite internal value

uint8 pos_reset_counter		# position reset to vision (alignment, feed reset, persistent rejection)
uint8 quat_reset_counter	# attitude reset to vision
uint8 ev_reset_counter		# the vision feed's reset_counter last seen
float32[3] pos_reset_delta	# output position change at the last position reset (m)
float32[4] quat_reset_delta	# output rotation at the last attitude reset (w, x, y, z)

float32[3] gyro_bias		# estimated gyro bias, body FRD (rad/s)
float32[3] accel_bias		# estimated accelerometer bias, body FRD (m/s^2)
float32[15] state_variance	# diagonal of the covariance: pos, vel, att, gyro bias, accel bias
float32 compute_time_us		# wall time of the last IMU step (us)
