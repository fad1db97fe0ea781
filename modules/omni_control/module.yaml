module_name: omni_control
param_prefix: OC_
parameters:
  - group: Omnidirectional control
    definitions:
      OC_XY_P:
        description:
          short: Horizontal position gain
          long: Velocity setpoint per metre of horizontal position error.
        type: float
        default: 1.2
        min: 0.0
        max: 10.0
        unit: '1/s'
        decimal: 3
      OC_Z_P:
        description:
          short: Vertical position gain
          long: Velocity setpoint per metre of vertical position error.
        type: float
        default: 1.5
        min: 0.0
        max: 10.0
        unit: '1/s'
        decimal: 3
      OC_XY_VEL_P:
        description:
          short: Horizontal velocity P gain
          long: Acceleration per m/s of horizontal velocity error.
        type: float
        default: 3.0
        min: 0.0
        max: 30.0
        unit: '1/s'
        decimal: 3
      OC_Z_VEL_P:
        description:
          short: Vertical velocity P gain
          long: Acceleration per m/s of vertical velocity error.
        type: float
        default: 4.0
        min: 0.0
        max: 30.0
        unit: '1/s'
        decimal: 3
      OC_XY_VEL_I:
        description:
          short: Horizontal velocity I gain
          long: Integral of the horizontal velocity error.
        type: float
        default: 2.0
        min: 0.0
        max: 30.0
        unit: '1/s^2'
        decimal: 3
      OC_Z_VEL_I:
        description:
          short: Vertical velocity I gain
          long: Integral of the vertical velocity error.
        type: float
        default: 2.0
        min: 0.0
        max: 30.0
        unit: '1/s^2'
        decimal: 3
      OC_XY_VEL_D:
        description:
          short: Horizontal velocity D gain
          long: On the estimated acceleration.
        type: float
        default: 0.1
        min: 0.0
        max: 2.0
        decimal: 3
      OC_Z_VEL_D:
        description:
          short: Vertical velocity D gain
          long: On the estimated acceleration.
        type: float
        default: 0.0
        min: 0.0
        max: 2.0
        decimal: 3
      OC_XY_VEL_MAX:
        description:
          short: Maximum horizontal speed
          long: Limit of the velocity setpoint.
        type: float
        default: 2.0
        min: 0.1
        max: 20.0
        unit: 'm/s'
        decimal: 3
      OC_Z_VEL_MAX_UP:
        description:
          short: Maximum climb speed
          long: Limit of the velocity setpoint upwards.
        type: float
        default: 1.5
        min: 0.1
        max: 10.0
        unit: 'm/s'
        decimal: 3
      OC_Z_VEL_MAX_DN:
        description:
          short: Maximum descent speed
          long: Limit of the velocity setpoint downwards.
        type: float
        default: 1.0
        min: 0.1
        max: 10.0
        unit: 'm/s'
        decimal: 3
      OC_ACC_XY_MAX:
        description:
          short: Maximum horizontal acceleration
          long: Limit of the acceleration setpoint.
        type: float
        default: 5.0
        min: 0.1
        max: 20.0
        unit: 'm/s^2'
        decimal: 3
      OC_ACC_Z_MAX:
        description:
          short: Maximum vertical acceleration
          long: Limit of the acceleration setpoint.
        type: float
        default: 6.0
        min: 0.1
        max: 20.0
        unit: 'm/s^2'
        decimal: 3
      OC_ROLL_P:
        description:
          short: Roll attitude gain
          long: Rate setpoint per radian of roll error.
        type: float
        default: 6.0
        min: 0.0
        max: 30.0
        unit: '1/s'
        decimal: 3
      OC_PITCH_P:
        description:
          short: Pitch attitude gain
          long: Rate setpoint per radian of pitch error.
        type: float
        default: 6.0
        min: 0.0
        max: 30.0
        unit: '1/s'
        decimal: 3
      OC_YAW_P:
        description:
          short: Yaw attitude gain
          long: Rate setpoint per radian of yaw error.
        type: float
        default: 3.0
        min: 0.0
        max: 30.0
        unit: '1/s'
        decimal: 3
      OC_RR_P:
        description:
          short: Roll rate P gain
          long: Angular acceleration per rad/s of roll rate error (torque = inertia times it).
        type: float
        default: 15.0
        min: 0.0
        max: 200.0
        unit: '1/s'
        decimal: 3
      OC_PR_P:
        description:
          short: Pitch rate P gain
          long: Angular acceleration per rad/s of pitch rate error.
        type: float
        default: 15.0
        min: 0.0
        max: 200.0
        unit: '1/s'
        decimal: 3
      OC_YR_P:
        description:
          short: Yaw rate P gain
          long: Angular acceleration per rad/s of yaw rate error.
        type: float
        default: 12.0
        min: 0.0
        max: 200.0
        unit: '1/s'
        decimal: 3
      OC_RR_I:
        description:
          short: Roll rate I gain
          long: Integral of the roll rate error.
        type: float
        default: 20.0
        min: 0.0
        max: 500.0
        unit: '1/s^2'
        decimal: 3
      OC_PR_I:
        description:
          short: Pitch rate I gain
          long: Integral of the pitch rate error.
        type: float
        default: 20.0
        min: 0.0
        max: 500.0
        unit: '1/s^2'
        decimal: 3
      OC_YR_I:
        description:
          short: Yaw rate I gain
          long: Integral of the yaw rate error.
        type: float
        default: 10.0
        min: 0.0
        max: 500.0
        unit: '1/s^2'
        decimal: 3
      OC_RR_D:
        description:
          short: Roll rate D gain
          long: "On the filtered angular acceleration (IMU_DGYRO_CUTOFF). Off by default: for a fully actuated rigid body a rate D term only adds virtual inertia (1 + D) and noise (0.3 made 0.12 N m of torque chatter in hover with the SITL IMU); raise it only for a frame with a lightly damped mode to fight."
        type: float
        default: 0.0
        min: 0.0
        max: 5.0
        decimal: 3
      OC_PR_D:
        description:
          short: Pitch rate D gain
          long: "On the filtered angular acceleration (IMU_DGYRO_CUTOFF). Off by default: for a fully actuated rigid body a rate D term only adds virtual inertia (1 + D) and noise (0.3 made 0.12 N m of torque chatter in hover with the SITL IMU); raise it only for a frame with a lightly damped mode to fight."
        type: float
        default: 0.0
        min: 0.0
        max: 5.0
        decimal: 3
      OC_RATE_MAX_RP:
        description:
          short: Maximum roll and pitch rate
          long: Limit of the rate setpoint.
        type: float
        default: 3.0
        min: 0.1
        max: 20.0
        unit: 'rad/s'
        decimal: 3
      OC_RATE_MAX_Y:
        description:
          short: Maximum yaw rate
          long: Limit of the rate setpoint.
        type: float
        default: 1.5
        min: 0.1
        max: 20.0
        unit: 'rad/s'
        decimal: 3
      OC_VELD_LP:
        description:
          short: Low-pass cutoff of the velocity derivative (velocity D term)
          long: "PX4's MPC_VELD_LP: the D term of the velocity loop acts on the measured velocity's derivative through this second-order low-pass."
        type: float
        default: 5.0
        min: 0.0
        max: 100.0
        unit: Hz
        decimal: 1
      OC_CONT_SCL:
        description:
          short: Feedback scale along a contact normal
          long: "While the arm pushes (external_wrench_feedforward.compliant_axis), the position and the velocity loop feedback along the contact normal are each scaled by this (stiffness by its square, damping by it): the wall holds the base there, and base motion driven by estimate noise would become force error. 1: no change."
        type: float
        default: 0.4
        min: 0.0
        max: 1.0
        decimal: 2
      OC_CONT_ARM:
        description:
          short: Fly on the arm's measurement along a contact normal
          long: "While the probe pushes and the contact has loaded (arm_contact_offset valid), the position and velocity along the contact normal come from the arm (commanded extension and compression against the surface: 0.06 mm and 0.3 mm/s from the truth in SITL) instead of the estimate (1.2 mm and 3.5 mm/s): the base holds where it was when the contact loaded, and estimate noise no longer moves it along the normal. No yield (OC_CONT_SCL) while measured. Off in the module, on in the omnindt airframe (with ARM_V_TOUCH 0.008: sitl_arm_test Range 1e5 N/m force RMSE 0.38 -> 0.04 N, base drift 15-19 -> 8-9 mm; sitl_arm_test EstimateOnly shows the contact figures without it). 0: the estimate everywhere."
        type: int32
        default: 0
        min: 0
        max: 1
      OC_FF_FMAX:
        description:
          short: Largest external feed-forward force
          long: "The external_wrench_feedforward sources (the arm's reaction, the balancer's residual) are summed and cut to this force along their own direction, so a source gone wrong cannot command the vehicle over. The arm's honest reaction stays under about 7 N (contact abort force plus link motion, calm sortie); a law driven into a singularity once sent 900 N. Each cut is counted in status and warned once a second."
        type: float
        default: 20.0
        min: 0.0
        max: 200.0
        unit: N
        decimal: 1
      OC_FF_MMAX:
        description:
          short: Largest external feed-forward torque
          long: "As OC_FF_FMAX for the summed feed-forward torque about the body origin (the arm's honest reaction stays under about 1.2 N m in the calm sortie)."
        type: float
        default: 5.0
        min: 0.0
        max: 50.0
        unit: N m
        decimal: 2
