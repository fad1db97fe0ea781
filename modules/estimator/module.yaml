module_name: estimator
param_prefix: EKF_
parameters:
  - group: Estimator
    definitions:
      EKF_GYR_NOISE:
        description:
          short: Gyro noise density
          long: >-
            White noise of the rate gyro; sets how fast the attitude uncertainty grows between vision samples.
        type: float
        default: 0.001
        min: 1.0e-5
        max: 0.1
        unit: rad/s/sqrt(Hz)
        decimal: 5
      EKF_ACC_NOISE:
        description:
          short: Accelerometer noise density
          long: >-
            White noise of the accelerometer (include vibration); larger values trust vision more for velocity.
        type: float
        default: 0.02
        min: 0.0001
        max: 1.0
        unit: m/s^2/sqrt(Hz)
        decimal: 4
      EKF_GYR_B_NOISE:
        description:
          short: Gyro bias random walk
          long: >-
            Process noise of the gyro bias states.
        type: float
        default: 0.0001
        min: 1.0e-7
        max: 0.01
        unit: rad/s^2/sqrt(Hz)
        decimal: 6
      EKF_ACC_B_NOISE:
        description:
          short: Accelerometer bias random walk
          long: >-
            Process noise of the accelerometer bias states.
        type: float
        default: 0.003
        min: 1.0e-6
        max: 0.1
        unit: m/s^3/sqrt(Hz)
        decimal: 5
      EKF_EV_CTRL:
        description:
          short: Vision aiding mask
          long: >-
            Bit 0 position, bit 1 velocity, bit 2 attitude. Unused groups are ignored (alignment still takes the pose).
        type: int32
        default: 7
        min: 0
        max: 7
      EKF_EVP_NOISE:
        description:
          short: Vision position noise floor
          long: >-
            Measurement noise used when the feed's position_variance is smaller or unknown.
        type: float
        default: 0.01
        min: 0.001
        max: 10.0
        unit: m
        decimal: 3
      EKF_EVA_NOISE:
        description:
          short: Vision attitude noise floor
          long: >-
            Measurement noise used when the feed's orientation_variance is smaller or unknown.
        type: float
        default: 0.01
        min: 0.0005
        max: 1.0
        unit: rad
        decimal: 4
      EKF_EVV_NOISE:
        description:
          short: Vision velocity noise floor
          long: >-
            Measurement noise used when the feed's velocity_variance is smaller or unknown.
        type: float
        default: 0.05
        min: 0.001
        max: 10.0
        unit: m/s
        decimal: 3
      EKF_EVP_GATE:
        description:
          short: Vision position innovation gate
          long: >-
            Samples whose innovation exceeds this many standard deviations on any axis are rejected.
        type: float
        default: 5.0
        min: 1.0
        max: 100.0
        unit: SD
        decimal: 1
      EKF_EVA_GATE:
        description:
          short: Vision attitude innovation gate
          long: >-
            Samples whose attitude innovation exceeds this many standard deviations on any axis are rejected.
        type: float
        default: 5.0
        min: 1.0
        max: 100.0
        unit: SD
        decimal: 1
      EKF_EVV_GATE:
        description:
          short: Vision velocity innovation gate
          long: >-
            Samples whose velocity innovation exceeds this many standard deviations on any axis are rejected.
        type: float
        default: 5.0
        min: 1.0
        max: 100.0
        unit: SD
        decimal: 1
      EKF_DELAY_MAX:
        description:
          short: Fusion horizon
          long: >-
            How far behind the newest IMU sample the filter runs. Must exceed the largest vision latency (30-50 ms for the companion's SLAM); older samples are dropped and counted.
        type: float
        default: 60.0
        min: 0.0
        max: 400.0
        unit: ms
        decimal: 1
      EKF_PRED_DT:
        description:
          short: Covariance propagation period
          long: >-
            IMU samples are batched over this period for the covariance prediction (the state itself is integrated on every sample).
        type: float
        default: 5.0
        min: 1.0
        max: 20.0
        unit: ms
        decimal: 1
      EKF_EV_LOST_T:
        description:
          short: Vision loss timeout
          long: >-
            vision_lost is raised when no vision sample has been fused for this long (sample time); the output then dead-reckons on the IMU.
        type: float
        default: 0.15
        min: 0.05
        max: 5.0
        unit: s
        decimal: 3
      EKF_NOAID_T:
        description:
          short: Position validity timeout
          long: >-
            xy_valid, z_valid and the velocity flags drop this long after the last fused vision sample.
        type: float
        default: 1.0
        min: 0.1
        max: 30.0
        unit: s
        decimal: 2
      EKF_REJ_RST_T:
        description:
          short: Reset after rejection
          long: >-
            When vision position (or attitude) is rejected continuously for this long the filter resets to the vision pose.
        type: float
        default: 0.5
        min: 0.05
        max: 30.0
        unit: s
        decimal: 2
