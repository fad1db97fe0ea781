# The SITL logger profile (rcS: logger start -p): every topic at its publish rate, so that a log
# shows the control loops as they ran (the 500 Hz loops: the airframe sets LOG_RATE_HZ 500),
# except the ones thinned below. Format:
# "topic [interval_ms]" per line; "*" is every topic not named here. The figures the scenario
# tests assert are computed from these rates.
* 0
# Ground truth at 250 Hz: enough for position/attitude metrics, a fifth of the bytes.
vehicle_ground_truth_odometry 4
vehicle_local_position_groundtruth 4
vehicle_attitude_groundtruth 20
# The arm plant's 1 kHz topics at the arm controller's 500 Hz (the logger polls at LOG_RATE_HZ 500).
sim_arm_body_load 2
sensor_ft_raw 2
ft_sensor_wrench 2
arm_joint_state 2
# Diagnostics at 50 Hz; big topics at 10 Hz.
estimator_status 20
echometer_ascan 100
