# The topics dds_bridge puts on DDS (read at `dds_bridge start`; `-t <file>` reads another).
# Wire names: rt/[<namespace>/]fmu/out/<topic> (vehicle -> companion) and rt/[<namespace>/]fmu/in/<topic>
# (companion -> vehicle). Types: px4_msgs/msg/* are px4_msgs release/1.15 layouts (msg/px4_msgs), so
# an unchanged ROS 2 node built against that px4_msgs reads and writes them; omnindt_msgs/msg/* are
# ours (msg/*.msg, the ROS 2 package build/ros2/omnindt_msgs). Keys: lib/dds/TopicTable.hpp.
#
# QoS classes and what a ROS 2 subscriber should ask for:
#   telemetry  best effort, transient local, keep last 1  -> rclcpp::SensorDataQoS()
#   state      reliable, transient local, keep last N     -> rclcpp::QoS(N).reliable().transient_local()
#                                                            (a default rclcpp::QoS(10) also matches,
#                                                            without the samples sent before it joined)
#   command    reliable, volatile, keep last 8 (inbound)  -> a default rclcpp::QoS(10) publisher
publications:
  # Estimate and IMU: high rate, best effort (a lost sample is superseded by the next).
  - topic: vehicle_odometry
    type: px4_msgs/msg/VehicleOdometry
    rate_limit: 100
    qos: telemetry
  - topic: vehicle_local_position
    type: px4_msgs/msg/VehicleLocalPosition
    rate_limit: 50
    qos: telemetry
    fill: {heading_good_for_control: 1}
  - topic: vehicle_attitude
    type: px4_msgs/msg/VehicleAttitude
    rate_limit: 100
    qos: telemetry
  - topic: sensor_combined
    type: px4_msgs/msg/SensorCombined
    rate_limit: 100
    qos: telemetry
  - topic: arm_status
    type: omnindt_msgs/msg/ArmStatus
    rate_limit: 50
    qos: telemetry
  - topic: timesync_status
    type: px4_msgs/msg/TimesyncStatus
    qos: telemetry
  # State: reliable and transient local, so a companion that joins late gets the latest at once.
  - topic: vehicle_status
    type: px4_msgs/msg/VehicleStatus
    rate_limit: 10
    qos: state
    drop: [failure_detector_status]   # ours: RC/vision/estimate/actuator bits; PX4's: roll, pitch, ...
    fill: {vehicle_type: 1, system_type: 14, system_id: param DDS_SYS_ID, component_id: 1}
  - topic: vehicle_command_ack         # the answer to every command (queued: each one goes out)
    type: px4_msgs/msg/VehicleCommandAck
    qos: state
    depth: 8
  - topic: vehicle_control_mode
    type: px4_msgs/msg/VehicleControlMode
    rate_limit: 10
    qos: state
  - topic: ndt_mission_status
    type: omnindt_msgs/msg/NdtMissionStatus
    rate_limit: 10
    qos: state
  - topic: thickness_measurement
    type: omnindt_msgs/msg/ThicknessMeasurement
    qos: state
    depth: 16          # a companion that joins late gets the last 16 measurements
  - topic: couplant_pump_status
    type: omnindt_msgs/msg/CouplantPump
    rate_limit: 2
    qos: state
  - topic: dds_bridge_status
    type: omnindt_msgs/msg/DdsBridgeStatus
    qos: state
  - topic: timesync_reply
    type: omnindt_msgs/msg/Timesync
    qos: state
    depth: 4
  - topic: sortie_plan_status          # the answer to a plan upload (build/bin/dds_plan_upload)
    type: omnindt_msgs/msg/SortiePlanStatus
    qos: state
    depth: 4
subscriptions:
  - topic: vehicle_visual_odometry     # the companion's SLAM feed, fused by the estimator
    type: px4_msgs/msg/VehicleOdometry
    check: visual_odometry
    rate_limit: 200
    qos: command
    depth: 1
  - topic: trajectory_setpoint          # offboard setpoints, NED
    uorb: offboard_trajectory_setpoint
    type: px4_msgs/msg/TrajectorySetpoint
    check: trajectory_setpoint
    rate_limit: 100
    qos: command
    depth: 1
  - topic: offboard_control_mode        # the offboard heartbeat (what the setpoints control)
    type: px4_msgs/msg/OffboardControlMode
    check: offboard_control_mode
    rate_limit: 100
    qos: command
    depth: 1
  - topic: vehicle_command              # arm, mode, takeoff, land, NDT triggers
    type: px4_msgs/msg/VehicleCommand
    check: vehicle_command
    rate_limit: 20
    qos: command
  - topic: timesync_request
    uorb: timesync_request
    type: omnindt_msgs/msg/Timesync
    check: timesync
    rate_limit: 50
    qos: command
  - topic: sortie_plan_chunk            # an inspection plan's text in pieces (answered on sortie_plan_status)
    type: omnindt_msgs/msg/SortiePlanChunk
    check: sortie_plan_chunk
    rate_limit: 100
    qos: command
    depth: 32
