module_name: simulator
param_prefix: SIM_
parameters:
  - group: Simulation
    definitions:
      SIM_SEED:
        description:
          short: Seed of every random process of the simulation
          long: Wind turbulence, sensor noise and random dropouts. Same seed, same flight.
        type: int32
        default: 1
        min: 0
        max: 2147483647
        reboot_required: true
      SIM_MASS:
        description:
          short: Vehicle mass
          long: Total mass of the simulated vehicle with arm and batteries at their reference place.
        type: float
        default: 6.4
        min: 0.5
        max: 50.0
        unit: kg
        decimal: 2
        reboot_required: true
      SIM_MOT_MAP:
        description:
          short: How the simulated ESCs read motor commands
          long: "0: speed-linear (omega = u omega_max); 1: thrust-linear (omega = sqrt(u) omega_max). Must match TA_MOT_NORM."
        type: int32
        default: 1
        min: 0
        max: 1
        reboot_required: true
      SIM_WIND_N:
        description:
          short: Mean wind, north component
          long: Velocity of the air (towards north).
        type: float
        default: 0.0
        min: -30.0
        max: 30.0
        unit: m/s
        reboot_required: true
      SIM_WIND_E:
        description:
          short: Mean wind, east component
          long: Velocity of the air (towards east).
        type: float
        default: 0.0
        min: -30.0
        max: 30.0
        unit: m/s
        reboot_required: true
      SIM_WIND_TURB:
        description:
          short: Turbulence standard deviation (horizontal axes; half of it vertically)
          long: First-order turbulence around the mean wind.
        type: float
        default: 0.0
        min: 0.0
        max: 10.0
        unit: m/s
        reboot_required: true
      SIM_GUST_T:
        description:
          short: Start of a scheduled gust (simulation time)
          long: Negative disables the gust.
        type: float
        default: -1.0
        min: -1.0
        max: 100000.0
        unit: s
        reboot_required: true
      SIM_GUST_DUR:
        description:
          short: Duration of the scheduled gust
          long: Including its 0.25 s ramps.
        type: float
        default: 2.0
        min: 0.1
        max: 600.0
        unit: s
        reboot_required: true
      SIM_GUST_N:
        description:
          short: Scheduled gust, north component
          long: Added to the mean wind while the gust lasts.
        type: float
        default: 0.0
        min: -30.0
        max: 30.0
        unit: m/s
        reboot_required: true
      SIM_GUST_E:
        description:
          short: Scheduled gust, east component
          long: Added to the mean wind while the gust lasts.
        type: float
        default: 0.0
        min: -30.0
        max: 30.0
        unit: m/s
        reboot_required: true
      SIM_IMU_RATE:
        description:
          short: IMU rate
          long: sensor_combined publication rate.
        type: float
        default: 500.0
        min: 100.0
        max: 1000.0
        unit: Hz
        reboot_required: true
      SIM_VIO_RATE:
        description:
          short: Visual odometry rate
          long: vehicle_visual_odometry publication rate (the companion's SLAM).
        type: float
        default: 30.0
        min: 1.0
        max: 200.0
        unit: Hz
        reboot_required: true
      SIM_VIO_LAT:
        description:
          short: Visual odometry latency
          long: Delay between taking a pose and its arrival.
        type: float
        default: 0.04
        min: 0.0
        max: 0.5
        unit: s
        reboot_required: true
      SIM_VIO_NOISE:
        description:
          short: Visual odometry position noise (1 sigma)
          long: Attitude noise is the same number in radians.
        type: float
        default: 0.003
        min: 0.0
        max: 1.0
        unit: m
        reboot_required: true
      SIM_VIO_DROP_T:
        description:
          short: Start of a scheduled vision dropout
          long: Negative disables it.
        type: float
        default: -1.0
        min: -1.0
        max: 100000.0
        unit: s
        reboot_required: true
      SIM_VIO_DROP_D:
        description:
          short: Duration of the scheduled vision dropout
          long: No vision samples taken in [SIM_VIO_DROP_T, SIM_VIO_DROP_T + SIM_VIO_DROP_D).
        type: float
        default: 1.0
        min: 0.0
        max: 100000.0
        unit: s
        reboot_required: true
      SIM_GT_RATE:
        description:
          short: Ground-truth publication rate
          long: vehicle_ground_truth_odometry and the *_groundtruth topics, for tests and logs.
        type: float
        default: 250.0
        min: 1.0
        max: 1000.0
        unit: Hz
        reboot_required: true
