# px4_msgs/msg/OffboardControlMode (release/1.15): which setpoint kinds an offboard source sends.
uint64 timestamp		# (us)
bool position
bool velocity
bool acceleration
bool attitude
bool body_rate
bool thrust_and_torque
bool direct_actuator
