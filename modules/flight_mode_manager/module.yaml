module_name: flight_mode_manager
param_prefix: FMM_
parameters:
  - group: Flight modes
    definitions:
      FMM_HOLD_DZ:
        description:
          short: "Stick deadband"
          long: "Sticks within this fraction of centre command nothing; the rest is rescaled to reach full speed at full stick."
        type: float
        default: 0.1
        min: 0.0
        max: 0.5
        decimal: 3
      FMM_VEL_XY:
        description:
          short: "Full-stick horizontal speed"
          long: "Position mode: roll/pitch at full deflection command this body-frame speed."
        type: float
        default: 2.0
        min: 0.1
        max: 10.0
        unit: m/s
        decimal: 2
      FMM_VEL_UP:
        description:
          short: "Full-throttle climb rate"
          long: "Position mode: throttle at +1 commands this climb rate."
        type: float
        default: 1.0
        min: 0.1
        max: 5.0
        unit: m/s
        decimal: 2
      FMM_VEL_DN:
        description:
          short: "Full-down descent rate"
          long: "Position mode: throttle at -1 commands this descent rate."
        type: float
        default: 0.7
        min: 0.1
        max: 5.0
        unit: m/s
        decimal: 2
      FMM_YAWRATE:
        description:
          short: "Full-stick yaw rate"
          long: "Position mode: yaw stick at full deflection commands this yaw rate."
        type: float
        default: 1.0
        min: 0.1
        max: 6.0
        unit: rad/s
        decimal: 2
      FMM_REF_XY:
        description:
          short: "Horizontal reference lead limit"
          long: "Position mode: the trajectory is kept within this horizontal distance of the estimate (no windup when the vehicle cannot follow)."
        type: float
        default: 0.5
        min: 0.05
        max: 5.0
        unit: m
        decimal: 2
      FMM_REF_Z:
        description:
          short: "Vertical reference lead limit"
          long: "Position mode: the trajectory is kept within this vertical distance of the estimate."
        type: float
        default: 0.3
        min: 0.05
        max: 5.0
        unit: m
        decimal: 2
      FMM_JERK_MAX:
        description:
          short: "Jerk limit in position mode"
          long: "Position mode (PX4's MPC_JERK_MAX): the stick velocity targets are reached, and a centred stick brakes to its stopping point, along a time-optimal trajectory whose jerk stays within this. Lower is smoother and brakes further."
        type: float
        default: 8.0
        min: 0.5
        max: 80.0
        unit: m/s^3
        decimal: 1
      FMM_JERK_AUTO:
        description:
          short: "Jerk limit in hold, takeoff and land"
          long: "Hold, takeoff and land (PX4's MPC_JERK_AUTO): braking into hold, the takeoff climb and the landing descent start and end with at most this jerk."
        type: float
        default: 4.0
        min: 0.5
        max: 80.0
        unit: m/s^3
        decimal: 1
      FMM_ACC_HOR:
        description:
          short: "Horizontal acceleration limit"
          long: "Largest horizontal acceleration of the trajectory in every mode, per axis (PX4's MPC_ACC_HOR); also the deceleration that decides where hold stops."
        type: float
        default: 3.0
        min: 0.2
        max: 15.0
        unit: m/s^2
        decimal: 2
      FMM_ACC_UP:
        description:
          short: "Upward acceleration limit"
          long: "Largest upward acceleration of the trajectory (PX4's MPC_ACC_UP_MAX): the start of a climb and the braking of a descent."
        type: float
        default: 4.0
        min: 0.2
        max: 15.0
        unit: m/s^2
        decimal: 2
      FMM_ACC_DOWN:
        description:
          short: "Downward acceleration limit"
          long: "Largest downward acceleration of the trajectory (PX4's MPC_ACC_DOWN_MAX): the start of a descent and the braking of a climb, as at the end of takeoff."
        type: float
        default: 3.0
        min: 0.2
        max: 9.0
        unit: m/s^2
        decimal: 2
      FMM_TKO_SPD:
        description:
          short: "Takeoff climb rate"
          long: "Takeoff climbs at this speed, jerk-limited (FMM_JERK_AUTO, FMM_ACC_UP, FMM_ACC_DOWN), and arrives at the target altitude without passing it."
        type: float
        default: 0.7
        min: 0.1
        max: 5.0
        unit: m/s
        decimal: 2
      FMM_LAND_SPD:
        description:
          short: "Landing descent rate"
          long: "Land mode descends at this rate (reached jerk-limited) until landed and disarmed."
        type: float
        default: 0.5
        min: 0.1
        max: 3.0
        unit: m/s
        decimal: 2
      FMM_DESC_SPD:
        description:
          short: "Vision-loss descent rate"
          long: "Descend failsafe (no position): level attitude and this descent rate."
        type: float
        default: 0.3
        min: 0.05
        max: 2.0
        unit: m/s
        decimal: 2
