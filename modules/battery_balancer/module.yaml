module_name: battery_balancer
param_prefix: BAL_
parameters:
  - group: Battery balancer
    definitions:
      BAL_RATE_HZ:
        description:
          short: "Balancer rate"
          long: "Balancer rate"
        type: int32
        default: 50
        min: 5
        max: 500
        unit: 'Hz'
      BAL_MASS:
        description:
          short: "Battery mass on the carriage"
          long: "Battery mass on the carriage"
        type: float
        default: 1.75
        min: 0.1
        max: 20.0
        unit: 'kg'
        decimal: 4
      BAL_K_AUTO:
        description:
          short: "Gain from the masses"
          long: "K = -m_arm / m_battery (exact cancellation of the arm's first moment inside the stroke); off: BAL_K."
        type: bool
        default: true
      BAL_K:
        description:
          short: "Balancer gain K"
          long: "x_batt = x0 + K (x_g - x_g,ref), used when BAL_K_AUTO is off."
        type: float
        default: -0.857
        min: -10.0
        max: 10.0
        decimal: 4
      BAL_X0:
        description:
          short: "Carriage neutral position"
          long: "Body X of the carriage that balances the airframe with the arm in its home pose (ARM_HOME_Q*), the reference x_g,ref."
        type: float
        default: -0.314
        min: -1.0
        max: 1.0
        unit: 'm'
        decimal: 4
      BAL_STROKE_MIN:
        description:
          short: "Carriage stroke, rear end"
          long: "Carriage stroke, rear end"
        type: float
        default: -0.45
        min: -1.0
        max: 1.0
        unit: 'm'
        decimal: 4
      BAL_STROKE_MAX:
        description:
          short: "Carriage stroke, front end"
          long: "Carriage stroke, front end"
        type: float
        default: 0.05
        min: -1.0
        max: 1.0
        unit: 'm'
        decimal: 4
      BAL_SPEED:
        description:
          short: "Carriage speed limit"
          long: "Carriage speed limit"
        type: float
        default: 0.25
        min: 0.01
        max: 2.0
        unit: 'm/s'
        decimal: 4
      BAL_TMO_MS:
        description:
          short: "Arm status timeout"
          long: "Older arm_status: the setpoint is held and the feed-forward marked invalid."
        type: int32
        default: 500
        min: 10
        max: 5000
        unit: 'ms'
      BAL_GT_ATT:
        description:
          short: "Use ground-truth attitude (SITL)"
          long: "Gravity direction from vehicle_attitude_groundtruth instead of vehicle_attitude."
        type: bool
        default: false
