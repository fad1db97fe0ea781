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
          long: "The integrated position reference is kept within this horizontal distance of the estimate (no windup when the vehicle cannot follow)."
        type: float
        default: 0.5
        min: 0.05
        max: 5.0
        unit: m
        decimal: 2
      FMM_REF_Z:
        description:
          short: "Vertical reference lead limit"
          long: "The integrated position reference is kept within this vertical distance of the estimate."
        type: float
        default: 0.3
        min: 0.05
        max: 5.0
        unit: m
        decimal: 2
      FMM_BRAKE_ACC:
        description:
          short: "Braking deceleration for hold"
          long: "Hold and land start at the point a vehicle braking at this deceleration would stop."
        type: float
        default: 2.0
        min: 0.1
        max: 20.0
        unit: m/s^2
        decimal: 2
      FMM_TKO_SPD:
        description:
          short: "Takeoff climb rate"
          long: "Takeoff raises the altitude setpoint at this rate up to the target."
        type: float
        default: 0.7
        min: 0.1
        max: 5.0
        unit: m/s
        decimal: 2
      FMM_LAND_SPD:
        description:
          short: "Landing descent rate"
          long: "Land mode descends at this rate until landed and disarmed."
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
