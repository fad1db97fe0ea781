module_name: template_module
param_prefix: TPL_
parameters:
  - group: Template
    definitions:
      TPL_SPEED_WARN:
        description:
          short: Horizontal speed warning
          long: >-
            template_module warns once (console and flight log) each time the estimated
            horizontal speed rises above this value.
        type: float
        default: 5.0
        min: 0.1
        max: 50.0
        unit: m/s
        decimal: 1
