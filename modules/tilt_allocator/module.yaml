module_name: tilt_allocator
param_prefix: TA_
parameters:
  - group: Tilt allocation
    definitions:
      TA_NS_TILT:
        description:
          short: Use the null space to minimise tilt motion
          long: >-
            When set, the allocator moves within the null space of the effectiveness matrix to
            keep tilt angles close to the previous ones while the wrench stays exact.
        type: bool
        default: true
      TA_TRQ_PRIO:
        description:
          short: Weight of torque over force when the wrench is infeasible
          long: "Row weight of the torque rows in the torque-first fallback (its cost weight is the square). 30 keeps attitude first without trading tens of newtons of force for a tenth of a newton metre of yaw in a rate-limited cycle: at 1000 the fallback made 0.3-0.7 full-scale motor jumps in single cycles."
        type: float
        default: 30.0
        min: 1.0
        max: 1.0e6
        decimal: 0
      TA_SRV_ERR_MAX:
        description:
          short: Servo monitor, angle error bound
          long: "A tilt unit whose measured angle (actuator_servos_status) differs from the response its commands should produce (a first-order lag TA_SRV_TAU whose speed saturates at the VEH_SRV_RATE rate limit, in the feedback's own time base) by more than this for TA_SRV_ERR_T is declared failed and held at its measured angle. The default is about 6 times the largest error seen in the fault matrix's flights (0.008 rad, gusts and contact included)."
        type: float
        default: 0.05
        min: 0.01
        max: 1.0
        unit: rad
        decimal: 3
      TA_SRV_ERR_T:
        description:
          short: Servo monitor, time above the bound
          long: "How long the angle error must stay above TA_SRV_ERR_MAX before the unit is declared failed."
        type: float
        default: 0.1
        min: 0.0
        max: 5.0
        unit: s
        decimal: 3
      TA_SRV_FB_TMO:
        description:
          short: Servo monitor, feedback timeout
          long: "A unit whose feedback was seen and then is missing (no actuator_servos_status, or NaN for the unit) this long is declared failed (reported; still commanded, since nothing says where it is). Units never heard from are not monitored."
        type: float
        default: 0.1
        min: 0.01
        max: 5.0
        unit: s
        decimal: 3
      TA_SRV_TAU:
        description:
          short: Servo monitor, assumed servo lag
          long: "Time constant of the tilt servos below their rate limit in the monitor's expected response. From the servo's datasheet or a step test."
        type: float
        default: 0.02
        min: 0.0
        max: 0.5
        unit: s
        decimal: 4
