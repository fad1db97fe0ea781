module_name: tilt_allocator
param_prefix: TA_
parameters:
  - group: Tilt allocation
    definitions:
      TA_FRAME:
        description:
          short: Tilt-rotor frame
          long: >-
            0: coaxial octa (4 arms at +-45/+-135 deg, one tilt servo per arm carrying a
            counter-rotating coaxial pair); 1: tilting hexa (6 arms, one rotor per tilt servo).
        type: int32
        default: 0
        min: 0
        max: 1
      TA_ARM_LEN:
        description:
          short: Distance from the body centre to each tilt unit, in the body XY plane
          long: The reference octa has rotors at (+-0.35, +-0.35) m, i.e. 0.495 m.
        type: float
        default: 0.495
        min: 0.05
        max: 3.0
        unit: m
        decimal: 3
      TA_COAX_DZ:
        description:
          short: Half the vertical distance between the two rotors of a coaxial pair
          long: Upper rotor at z = -TA_COAX_DZ, lower at +TA_COAX_DZ (body FRD), at zero tilt.
        type: float
        default: 0.05
        min: 0.0
        max: 0.5
        unit: m
        decimal: 3
      TA_COAX_EFF:
        description:
          short: Thrust efficiency of the lower rotor of a coaxial pair
          long: Lower rotors work in the upper rotor's wake; 1 means no loss.
        type: float
        default: 1.0
        min: 0.5
        max: 1.0
        decimal: 2
      TA_ROTOR_KF:
        description:
          short: Rotor thrust coefficient k_f
          long: Thrust = k_f * omega^2.
        type: float
        default: 9.84e-6
        min: 1.0e-8
        max: 1.0e-3
        unit: N/(rad/s)^2
        decimal: 8
      TA_ROTOR_KM:
        description:
          short: Rotor moment ratio k_m
          long: Drag torque about the rotor axis = k_m * thrust.
        type: float
        default: 0.016
        min: 0.0
        max: 0.2
        unit: m
        decimal: 4
      TA_ROTOR_WMAX:
        description:
          short: Maximum rotor speed
          long: With k_f this sets the maximum thrust per rotor (11.9 N for the reference rotors).
        type: float
        default: 1100.0
        min: 10.0
        max: 10000.0
        unit: rad/s
        decimal: 1
      TA_ROTOR_TMIN:
        description:
          short: Minimum thrust of a running rotor
          long: Idle thrust while armed; the allocator never commands less to a working rotor.
        type: float
        default: 0.0
        min: 0.0
        max: 5.0
        unit: N
        decimal: 2
      TA_SRV_MIN:
        description:
          short: Tilt servo minimum angle
          long: Lower end of the servo range; servo command -1 maps to this angle.
        type: float
        default: -2.0
        min: -3.1416
        max: 0.0
        unit: rad
        decimal: 3
      TA_SRV_MAX:
        description:
          short: Tilt servo maximum angle
          long: Upper end of the servo range; servo command +1 maps to this angle.
        type: float
        default: 2.0
        min: 0.0
        max: 3.1416
        unit: rad
        decimal: 3
      TA_SRV_RATE:
        description:
          short: Tilt servo rate limit
          long: Largest tilt angle change per second the allocator commands.
        type: float
        default: 3.1416
        min: 0.01
        max: 50.0
        unit: rad/s
        decimal: 3
      TA_NS_TILT:
        description:
          short: Use the null space to minimise tilt motion
          long: >-
            When set, the allocator moves within the null space of the effectiveness matrix to
            keep tilt angles close to the previous ones while the wrench stays exact.
        type: bool
        default: true
      TA_MOT_NORM:
        description:
          short: Motor command normalisation
          long: "0: thrust-linear (command = thrust / max thrust); 1: speed-linear (omega / omega max)."
        type: int32
        default: 0
        min: 0
        max: 1
      TA_TRQ_PRIO:
        description:
          short: Weight of torque over force when the wrench is infeasible
          long: Row weight of the torque rows in the torque-first fallback.
        type: float
        default: 1000.0
        min: 1.0
        max: 1.0e6
        decimal: 0
      TA_FMAX_XY:
        description:
          short: Force at normalised thrust 1 along body x and y
          long: vehicle_thrust_setpoint.xyz[0..1] = F / TA_FMAX_XY.
        type: float
        default: 60.0
        min: 1.0
        max: 1000.0
        unit: N
        decimal: 1
      TA_FMAX_Z:
        description:
          short: Force at normalised thrust 1 along body z
          long: vehicle_thrust_setpoint.xyz[2] = F / TA_FMAX_Z; hover is -m g / TA_FMAX_Z.
        type: float
        default: 100.0
        min: 1.0
        max: 1000.0
        unit: N
        decimal: 1
      TA_MMAX_XY:
        description:
          short: Torque at normalised torque 1 about body x and y
          long: vehicle_torque_setpoint.xyz[0..1] = M / TA_MMAX_XY.
        type: float
        default: 10.0
        min: 0.1
        max: 500.0
        unit: N m
        decimal: 2
      TA_MMAX_Z:
        description:
          short: Torque at normalised torque 1 about body z
          long: vehicle_torque_setpoint.xyz[2] = M / TA_MMAX_Z.
        type: float
        default: 10.0
        min: 0.1
        max: 500.0
        unit: N m
        decimal: 2
