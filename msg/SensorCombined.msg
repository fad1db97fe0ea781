# IMU sample (PX4 semantics): gyro and accelerometer, body FRD.
uint64 timestamp		# time of the gyro sample (us)
int32 RELATIVE_TIMESTAMP_INVALID = 2147483647

float32[3] gyro_rad		# angular rate (rad/s)
uint32 gyro_integral_dt		# integration period of the gyro sample (us)

int32 accelerometer_timestamp_relative	# accelerometer time minus timestamp (us)
float32[3] accelerometer_m_s2	# specific force (m/s^2): reads (0, 0, -9.81) at rest
uint32 accelerometer_integral_dt	# integration period of the accelerometer sample (us)

uint8 CLIPPING_X = 1
uint8 CLIPPING_Y = 2
uint8 CLIPPING_Z = 4
uint8 accelerometer_clipping
uint8 gyro_clipping
uint8 accel_calibration_count
uint8 gyro_calibration_count
