# The IMU processing chain between the sensor and the rate controller (PX4's sensors /
# vehicle_angular_velocity), with PX4's parameter names: the gyro low-pass and an optional notch
# at the rotor frequency for the angular velocity the rate loop uses, and the D-term low-pass
# of its derivative. The estimator module runs it on every IMU sample.
module_name: sensors
param_prefix: IMU_
parameters:
  - group: Sensors
    definitions:
      IMU_GYRO_CUTOFF:
        description:
          short: Low-pass cutoff of the angular velocity for control
          long: "Second-order Butterworth on the bias-corrected gyro (vehicle_angular_velocity.xyz). 0 disables. Lower removes more rotor vibration and adds phase lag to the rate loop."
        type: float
        default: 40.0
        min: 0.0
        max: 1000.0
        unit: Hz
        decimal: 1
      IMU_DGYRO_CUTOFF:
        description:
          short: Low-pass cutoff of the angular acceleration (rate-loop D term)
          long: "Second-order Butterworth on the derivative of the (notched) gyro (vehicle_angular_velocity.xyz_derivative). Without it the D term differentiates noise: 0.5 N m of torque chatter in hover."
        type: float
        default: 30.0
        min: 0.0
        max: 1000.0
        unit: Hz
        decimal: 1
      IMU_GYRO_NF0_FRQ:
        description:
          short: Notch frequency of the gyro filter
          long: "Centre of a notch before the low-passes, e.g. the rotor frequency at hover (speed / 2 pi). 0 disables."
        type: float
        default: 0.0
        min: 0.0
        max: 1000.0
        unit: Hz
        decimal: 1
      IMU_GYRO_NF0_BW:
        description:
          short: Notch bandwidth of the gyro filter
          long: "-3 dB width of the notch."
        type: float
        default: 40.0
        min: 1.0
        max: 500.0
        unit: Hz
        decimal: 1
