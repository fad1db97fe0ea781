module_name: arm_sim
param_prefix: ASIM_
parameters:
  - group: SITL arm
    definitions:
      ASIM_SRV_TAU:
        description:
          short: "Joint servo lag"
          long: "Each servo is a critically damped position loop (omega = 2 / tau) following arm_joint_setpoint interpolated with its velocity: a ramp trails by tau times its rate."
        type: float
        default: 0.02
        min: 0.001
        max: 0.5
        unit: 's'
        decimal: 4
      ASIM_SRV_RMAX:
        description:
          short: "Joint servo rate limit"
          long: "The lower of this and the URDF velocity limit applies to each joint."
        type: float
        default: 3.0
        min: 0.1
        max: 10.0
        unit: 'rad/s'
        decimal: 4
      ASIM_SURF_EN:
        description:
          short: "Contact surface present"
          long: "The plane exists (arm_sim surface on/off changes it at run time)."
        type: bool
        default: false
      ASIM_SURF_N:
        description:
          short: "Surface point, north"
          long: "A point on the contact plane, world NED."
        type: float
        default: 0.7
        min: -100.0
        max: 100.0
        unit: 'm'
        decimal: 4
      ASIM_SURF_E:
        description:
          short: "Surface point, east"
          long: "Surface point, east"
        type: float
        default: 0.0
        min: -100.0
        max: 100.0
        unit: 'm'
        decimal: 4
      ASIM_SURF_D:
        description:
          short: "Surface point, down"
          long: "Surface point, down"
        type: float
        default: -1.5
        min: -100.0
        max: 100.0
        unit: 'm'
        decimal: 4
      ASIM_SURF_NX:
        description:
          short: "Surface normal, north"
          long: "Outward normal (into free space), world NED; normalised in use."
        type: float
        default: -1.0
        min: -1.0
        max: 1.0
        decimal: 4
      ASIM_SURF_NY:
        description:
          short: "Surface normal, east"
          long: "Surface normal, east"
        type: float
        default: 0.0
        min: -1.0
        max: 1.0
        decimal: 4
      ASIM_SURF_NZ:
        description:
          short: "Surface normal, down"
          long: "Surface normal, down"
        type: float
        default: 0.0
        min: -1.0
        max: 1.0
        decimal: 4
      ASIM_SURF_K:
        description:
          short: "Contact stiffness"
          long: "Probe, gel, sensor and structure compliance lumped in one normal spring (1e2 to 1e5 N/m)."
        type: float
        default: 10000.0
        min: 1.0
        max: 1000000.0
        unit: 'N/m'
        decimal: 4
      ASIM_SURF_C:
        description:
          short: "Contact damping"
          long: "Normal damping; the normal force never pulls (clamped at 0)."
        type: float
        default: 20.0
        min: 0.0
        max: 10000.0
        unit: 'N s/m'
        decimal: 4
      ASIM_SURF_MU:
        description:
          short: "Coulomb friction coefficient"
          long: "Stick-slip: a tangential spring of the contact stiffness anchored on touch, slipping beyond mu times the normal force. 0: frictionless."
        type: float
        default: 0.0
        min: 0.0
        max: 2.0
        decimal: 4
      ASIM_FT_NF:
        description:
          short: "F/T force noise"
          long: "Standard deviation per sample of each force channel."
        type: float
        default: 0.01
        min: 0.0
        max: 1.0
        unit: 'N'
        decimal: 4
      ASIM_FT_NT:
        description:
          short: "F/T torque noise"
          long: "Standard deviation per sample of each torque channel."
        type: float
        default: 0.0005
        min: 0.0
        max: 0.1
        unit: 'N m'
        decimal: 4
      ASIM_FT_BIAS_F:
        description:
          short: "F/T initial force bias"
          long: "Magnitude of a fixed per-channel bias at start (signs from the seed); torque bias is 2 % of it in N m."
        type: float
        default: 0.3
        min: 0.0
        max: 10.0
        unit: 'N'
        decimal: 4
      ASIM_FT_DRIFT:
        description:
          short: "F/T bias drift"
          long: "Random-walk intensity of the force bias (torque: 2 % of it)."
        type: float
        default: 0.001
        min: 0.0
        max: 1.0
        unit: 'N/sqrt(s)'
        decimal: 4
      ASIM_SEED:
        description:
          short: "Noise seed"
          long: "Same seed, same noise (lockstep determinism)."
        type: int32
        default: 1
        min: 0
        max: 1000000
      ASIM_BAT_TAU:
        description:
          short: "Carriage lag"
          long: "The belt drive is a critically damped position loop (omega = 2 / tau), rate limited by VEH_BAT_RATE."
        type: float
        default: 0.05
        min: 0.001
        max: 1.0
        unit: 's'
        decimal: 4
      ASIM_SRV_AMAX:
        description:
          short: "Joint servo acceleration limit"
          long: "The servos are critically damped position loops (omega = 2 / ASIM_SRV_TAU) limited in acceleration and rate."
        type: float
        default: 100.0
        min: 1.0
        max: 10000.0
        unit: 'rad/s^2'
        decimal: 2
      ASIM_FT_RATE:
        description:
          short: "F/T sensor and joint feedback rate"
          long: "Each F/T sample is the mean wrench over its interval (an integrating, anti-aliased sensor); the servos report their joint state at the same rate. At the arm controller's 500 Hz the force input of its impedance is noisier per cycle (the live-gain-change jerk doubled): 1 kHz."
        type: float
        default: 1000.0
        min: 50.0
        max: 1000.0
        unit: 'Hz'
        decimal: 1
