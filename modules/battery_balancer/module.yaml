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
      BAL_TMO_MS:
        description:
          short: "Arm status timeout"
          long: "Older arm_status: the setpoint is held and the feed-forward marked invalid."
        type: int32
        default: 500
        min: 10
        max: 5000
        unit: 'ms'
