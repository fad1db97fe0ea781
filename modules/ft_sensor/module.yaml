module_name: ft_sensor
param_prefix: FTS_
parameters:
  - group: F/T sensor
    definitions:
      FTS_LP_HZ:
        description:
          short: "F/T low-pass cutoff"
          long: "First-order low-pass on the compensated wrench."
        type: float
        default: 15.0
        min: 0.5
        max: 200.0
        unit: 'Hz'
        decimal: 4
      FTS_DB_F:
        description:
          short: "Force deadband"
          long: "Continuous deadband sign(x) max(|x| - t, 0) per channel. It reads a push t light; arm_controller restores the push along the probe axis above the band (it reads this parameter), the other channels keep it, which keeps free-air noise out of the approach impedance (at 0.002 N, the filtered noise at 1 kHz and 15 Hz, the joint commands in free air step twice as much)."
        type: float
        default: 0.01
        min: 0.0
        max: 5.0
        unit: 'N'
        decimal: 4
      FTS_DB_T:
        description:
          short: "Torque deadband"
          long: "Continuous deadband on each torque channel. Kept small: the deadband does not commute with moving the wrench to the probe tip, and the rotational impedance (0.1 N m/rad) turns a 2 mN m distortion into 20 mrad of tool rotation."
        type: float
        default: 0.0005
        min: 0.0
        max: 1.0
        unit: 'N m'
        decimal: 4
      FTS_STALE_MS:
        description:
          short: "Stale timeout"
          long: "No raw sample for longer: the wrench is flagged stale (invalid)."
        type: int32
        default: 50
        min: 2
        max: 1000
        unit: 'ms'
      FTS_SAT_F:
        description:
          short: "Force saturation limit"
          long: "A raw force channel beyond this is flagged saturated (invalid)."
        type: float
        default: 60.0
        min: 1.0
        max: 1000.0
        unit: 'N'
        decimal: 4
      FTS_SAT_T:
        description:
          short: "Torque saturation limit"
          long: "Torque saturation limit"
        type: float
        default: 2.0
        min: 0.01
        max: 100.0
        unit: 'N m'
        decimal: 4
      FTS_TARE_N:
        description:
          short: "Tare sample count"
          long: "Samples averaged by a tare."
        type: int32
        default: 100
        min: 1
        max: 10000
      FTS_TARE_QD:
        description:
          short: "Tare joint speed limit"
          long: "Any joint faster during the tare: refused (moving)."
        type: float
        default: 0.02
        min: 0.0
        max: 1.0
        unit: 'rad/s'
        decimal: 4
      FTS_TARE_FSTD:
        description:
          short: "Tare force spread limit"
          long: "Standard deviation above this during the tare: refused (noisy)."
        type: float
        default: 0.1
        min: 0.0
        max: 10.0
        unit: 'N'
        decimal: 4
      FTS_TARE_TSTD:
        description:
          short: "Tare torque spread limit"
          long: "Tare torque spread limit"
        type: float
        default: 0.005
        min: 0.0
        max: 1.0
        unit: 'N m'
        decimal: 4
      FTS_TARE_BLND:
        description:
          short: "Re-tare blend time"
          long: "A new tare moves the bias over this time (no step in the controller)."
        type: float
        default: 0.5
        min: 0.0
        max: 10.0
        unit: 's'
        decimal: 4
