# Raw 6-axis force/torque sensor reading, sensor frame (ft_sensor link of the URDF, x along the
# probe). What acts on the tool side of the sensor; not tared, not compensated.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# time of the measurement (us)
float32[3] force		# (N), sensor frame
float32[3] torque		# about the sensor origin (N m), sensor frame
