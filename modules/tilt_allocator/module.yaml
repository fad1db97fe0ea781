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
