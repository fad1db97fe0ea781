# Vehicle odometry (PX4 semantics): the estimator's output, and the external vision feed
# (a companion's visual SLAM) under vehicle_visual_odometry. Quaternion w, x, y, z, rotating
# FRD body into the pose frame.
uint64 timestamp		# time since boot (us)
uint64 timestamp_sample		# time the pose was observed (us); the feed arrives later than this

uint8 POSE_FRAME_UNKNOWN = 0
uint8 POSE_FRAME_NED = 1
uint8 POSE_FRAME_FRD = 2
uint8 pose_frame
float32[3] position		# in the pose frame (m)
float32[4] q			# body FRD to pose frame, (w, x, y, z)

uint8 VELOCITY_FRAME_UNKNOWN = 0
uint8 VELOCITY_FRAME_NED = 1
uint8 VELOCITY_FRAME_FRD = 2
uint8 VELOCITY_FRAME_BODY_FRD = 3
uint8 velocity_frame
float32[3] velocity		# in the velocity frame (m/s)
float32[3] angular_velocity	# body FRD (rad/s)

float32[3] position_variance	# (m^2)
float32[3] orientation_variance	# (rad^2)
float32[3] velocity_variance	# (m^2/s^2)

uint8 reset_counter		# increments on every discontinuity
int8 quality			# 0 unknown, 1..100 quality, -1 failed

# TOPICS vehicle_odometry vehicle_visual_odometry
# TOPICS vehicle_ground_truth_odometry
