# px4_msgs/msg/SensorCombined (release/1.15): IMU, body FRD.
uint64 timestamp		# (us)
float32[3] gyro_rad		# (rad/s)
uint32 gyro_integral_dt		# (us)
int32 accelerometer_timestamp_relative	# (us)
float32[3] accelerometer_m_s2	# (m/s^2)
uint32 accelerometer_integral_dt	# (us)
uint8 accelerometer_clipping
uint8 gyro_clipping
uint8 accel_calibration_count
uint8 gyro_calibration_count
