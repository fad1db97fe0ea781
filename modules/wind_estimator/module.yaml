module_name: wind_estimator
param_prefix: EKF2_
parameters:
  - group: Wind estimator
    definitions:
      EKF2_DRAG_CTRL:
        description:
          short: Wind from the body drag
          long: >-
            1: estimate the horizontal wind from the external specific force through the body drag model
            (PX4's multirotor drag fusion, here for rotors that push in any direction). 0: no wind topic.
        type: int32
        default: 1
        min: 0
        max: 1
      EKF2_BCOEF_X:
        description:
          short: Ballistic coefficient, body x
          long: >-
            Quadratic drag along body x as PX4 writes it: specific force = rho v|v| / (2 BCOEF). Set by the
            airframe from the vehicle's measured drag (PX4's default 100 if it has none).
        type: float
        default: 100.0
        min: 1.0
        max: 1000.0
        unit: kg/m^2
        decimal: 1
      EKF2_BCOEF_Y:
        description:
          short: Ballistic coefficient, body y
          long: >-
            As EKF2_BCOEF_X, along body y.
        type: float
        default: 100.0
        min: 1.0
        max: 1000.0
        unit: kg/m^2
        decimal: 1
      EKF2_MCOEF:
        description:
          short: Rotor momentum drag coefficient
          long: >-
            Linear drag (rotor momentum drag and linear body drag) per unit mass: specific force = MCOEF v. It sets
            how much a calm-air reading tells: near zero airspeed only this term changes the force.
        type: float
        default: 0.15
        min: 0.001
        max: 1.0
        unit: 1/s
        decimal: 3
      EKF2_DRAG_NOISE:
        description:
          short: Specific drag force noise variance
          long: >-
            Variance of the external specific force per 20 ms update once the rotors' force and the arm's
            reaction are taken out (thrust model error, servo lag, vibration). Larger: smoother, slower.
        type: float
        default: 0.01
        min: 1.0e-5
        max: 10.0
        unit: (m/s^2)^2
        decimal: 5
      EKF2_WIND_NSD:
        description:
          short: Wind process noise
          long: >-
            Random walk of the wind between updates: how fast a gust is followed.
        type: float
        default: 0.2
        min: 0.001
        max: 10.0
        unit: m/s/sqrt(s)
        decimal: 3
