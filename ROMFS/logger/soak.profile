# The soak's logger profile (test/sitl/soak_test.cpp, `make soak`): an hour of flight in a few MB.
# Every record and state change the soak's figures are computed from, the vehicle at 10 Hz.
thickness_measurement 0
ndt_mission_status 100
vehicle_status 100
failure_detector_status 0
battery_status 1000
vehicle_ground_truth_odometry 100
sim_arm_body_load 100
cpuload 1000
