module_name: gauge_sim
param_prefix: GSIM_
parameters:
  - group: SITL thickness gauge and couplant pump
    definitions:
      GSIM_THICK:
        description:
          short: "Plate thickness"
          long: "True wall thickness the simulated gauge measures while coupled (`gauge_sim thickness <mm>` sets it)."
        type: float
        default: 19.0
        min: 0.5
        max: 500.0
        unit: 'mm'
        decimal: 3
      GSIM_VEL:
        description:
          short: "Plate sound velocity"
          long: "Sound velocity of the simulated plate. The gauge sends thickness * 6400 / GSIM_VEL (its reference velocity); the driver recovers the thickness when ECHO_VEL matches."
        type: float
        default: 5920.0
        min: 1000.0
        max: 12000.0
        unit: 'm/s'
        decimal: 1
      GSIM_NOISE:
        description:
          short: "Reading noise"
          long: "Standard deviation of the thickness noise before the gauge rounds to its resolution."
        type: float
        default: 0.01
        min: 0.0
        max: 1.0
        unit: 'mm'
        decimal: 4
      GSIM_HIRES:
        description:
          short: "High resolution"
          long: "Status resolution bit: 0.05 mm (0.002 in) when set, 0.1 mm (0.005 in) otherwise."
        type: bool
        default: true
      GSIM_INCH:
        description:
          short: "Imperial units"
          long: "Status units bit: the gauge sends inches (the driver then marks samples not valid)."
        type: bool
        default: false
      GSIM_ECHOES:
        description:
          short: "Echo count when coupled"
          long: "Back-wall echoes reported in a reading (3 in multiple-echo mode)."
        type: int32
        default: 3
        min: 0
        max: 3
      GSIM_RATE_HZ:
        description:
          short: "Packet rate"
          long: "Packets per second on the line (a Cygnus sends 4)."
        type: float
        default: 4.0
        min: 0.5
        max: 50.0
        unit: 'Hz'
        decimal: 2
      GSIM_F_MIN:
        description:
          short: "Coupling force, lower bound"
          long: "Below this normal force the probe is not coupled (no reading)."
        type: float
        default: 2.5
        min: 0.0
        max: 50.0
        unit: 'N'
        decimal: 3
      GSIM_F_MAX:
        description:
          short: "Coupling force, upper bound"
          long: "Above this normal force the gel is squeezed out (no reading)."
        type: float
        default: 5.0
        min: 0.1
        max: 100.0
        unit: 'N'
        decimal: 3
      GSIM_ALIGN_DEG:
        description:
          short: "Coupling alignment limit"
          long: "Largest angle between the probe axis and the surface normal that still gives a reading."
        type: float
        default: 3.0
        min: 0.1
        max: 45.0
        unit: 'deg'
        decimal: 2
      GSIM_PUMP_MLS:
        description:
          short: "Pump flow"
          long: "Couplant the pump moves from the reservoir to the tip per second of running."
        type: float
        default: 0.5
        min: 0.01
        max: 10.0
        unit: 'ml/s'
        decimal: 3
      GSIM_DOSE_ML:
        description:
          short: "Full dose"
          long: "Gel on the tip that couples the probe (1 s of pumping with the defaults)."
        type: float
        default: 0.5
        min: 0.01
        max: 10.0
        unit: 'ml'
        decimal: 3
      GSIM_GEL_ML:
        description:
          short: "Reservoir at start"
          long: "Couplant in the reservoir when gauge_sim starts; an empty reservoir dispenses nothing."
        type: float
        default: 20.0
        min: 0.0
        max: 1000.0
        unit: 'ml'
        decimal: 2
        reboot_required: true
      GSIM_PUMP_TMAX:
        description:
          short: "Longest pump run"
          long: "A couplant_pump command asking for a longer run is refused."
        type: float
        default: 10.0
        min: 0.1
        max: 60.0
        unit: 's'
        decimal: 2
      GSIM_GEL_USES:
        description:
          short: "Contacts per dose"
          long: "Contacts one dose lasts before the tip is dry (a contact ends after 0.1 s of free air, so bounces count once)."
        type: int32
        default: 3
        min: 1
        max: 100
      GSIM_SEED:
        description:
          short: "Random seed"
          long: "Seeds the reading noise and the garbage fault's bytes."
        type: int32
        default: 1
        min: 0
        max: 1000000
