module_name: load_mon
param_prefix: LM_
parameters:
  - group: System
    definitions:
      LM_INTERVAL:
        description:
          short: Load report interval
          long: Time between two cpuload publications.
        type: float
        default: 0.5
        min: 0.05
        max: 10.0
        unit: s
        decimal: 2
