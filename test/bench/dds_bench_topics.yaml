# The telemetry set of the DDS benchmark: the default table's outbound topics (ROMFS/dds/
# dds_topics.yaml), published by the benchmark at the default table's rate limits. The limits here
# are twice those, so that the benchmark's own scheduling jitter (a late sample followed by an
# on-time one) never makes the bridge drop a sample that the bare writer sends.
publications:
  - {topic: vehicle_odometry, type: px4_msgs/msg/VehicleOdometry, rate_limit: 200, qos: telemetry}
  - {topic: vehicle_local_position, type: px4_msgs/msg/VehicleLocalPosition, rate_limit: 100, qos: telemetry}
  - {topic: vehicle_attitude, type: px4_msgs/msg/VehicleAttitude, rate_limit: 200, qos: telemetry}
  - {topic: sensor_combined, type: px4_msgs/msg/SensorCombined, rate_limit: 200, qos: telemetry}
  - {topic: arm_status, type: omnindt_msgs/msg/ArmStatus, rate_limit: 100, qos: telemetry}
  - {topic: vehicle_status, type: px4_msgs/msg/VehicleStatus, rate_limit: 20, qos: state, drop: [failure_detector_status]}
  - {topic: vehicle_control_mode, type: px4_msgs/msg/VehicleControlMode, rate_limit: 20, qos: state}
  - {topic: ndt_mission_status, type: omnindt_msgs/msg/NdtMissionStatus, rate_limit: 20, qos: state}
