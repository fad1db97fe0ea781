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
      SIM_BAT_START:
        description:
          short: Battery charge at boot
          long: "The simulated battery's remaining fraction at boot (battery_status at 10 Hz). `simulator battery <fraction>` sets it at any time."
        type: float
        default: 1.0
        min: 0.0
        max: 1.0
        decimal: 3
      SIM_BAT_T:
        description:
          short: Battery endurance
          long: "Seconds armed from full to empty: the battery drains at a constant 1/SIM_BAT_T per second while armed (the hover draw; manoeuvres and contact are not modelled). Warnings: LOW below 15 %, CRITICAL below 7 %, EMERGENCY below 3 %."
        type: float
        default: 1500.0
        min: 10.0
        max: 100000.0
        unit: s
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
      SIM_KF_ERR:
        description:
          short: Thrust-constant error of the simulated rotors
          long: "Relative error of k_f against the vehicle description (VEH_ROTOR_KF), common to all rotors: -0.03 = 3 % weaker. The controller and allocator never see it."
        type: float
        default: -0.03
        min: -0.4
        max: 0.4
        decimal: 3
        reboot_required: true
      SIM_KF_SPREAD:
        description:
          short: Rotor-to-rotor spread of the thrust constant
          long: "Standard deviation of an extra per-rotor k_f error (drawn from SIM_SEED)."
        type: float
        default: 0.015
        min: 0.0
        max: 0.2
        decimal: 3
        reboot_required: true
      SIM_MASS_ERR:
        description:
          short: Mass error of the simulated vehicle
          long: "Relative error of the mass against VEH_MASS (cables, couplant, screws nobody weighed)."
        type: float
        default: 0.03
        min: -0.4
        max: 0.4
        decimal: 3
        reboot_required: true
      SIM_COM_X:
        description:
          short: Centre-of-mass offset, body x
          long: "Where the simulated vehicle's centre of mass really is, relative to the described one (VEH_*: the body origin)."
        type: float
        default: 0.006
        min: -0.1
        max: 0.1
        unit: m
        decimal: 4
        reboot_required: true
      SIM_COM_Y:
        description:
          short: Centre-of-mass offset, body y
          long: "See SIM_COM_X."
        type: float
        default: -0.004
        min: -0.1
        max: 0.1
        unit: m
        decimal: 4
        reboot_required: true
      SIM_COM_Z:
        description:
          short: Centre-of-mass offset, body z
          long: "See SIM_COM_X."
        type: float
        default: 0.01
        min: -0.1
        max: 0.1
        unit: m
        decimal: 4
        reboot_required: true
      SIM_I_ERR:
        description:
          short: Inertia error of the simulated vehicle
          long: "Relative error of each principal moment of inertia against VEH_IXX/IYY/IZZ."
        type: float
        default: 0.08
        min: -0.4
        max: 0.4
        decimal: 3
        reboot_required: true
      SIM_SRV_TAU:
        description:
          short: Tilt servo lag
          long: "First-order lag of the simulated tilt servos before their rate limit (the description assumes an ideal rate-limited servo)."
        type: float
        default: 0.02
        min: 0.0
        max: 0.5
        unit: s
        decimal: 4
        reboot_required: true
      SIM_SRV_BLASH:
        description:
          short: Tilt servo backlash
          long: "Play of the tilt servos' gear train: the output lags a reversal by this angle."
        type: float
        default: 0.004
        min: 0.0
        max: 0.1
        unit: rad
        decimal: 4
        reboot_required: true
      SIM_SRV_FB_RATE:
        description:
          short: Tilt servo feedback rate
          long: "Rate of actuator_servos_status, the measured tilt angles (a smart servo's position report or an encoder on the tilt shaft, output side). 0: the servos report nothing (an airframe without feedback; the allocator's servo monitor then stays off)."
        type: float
        default: 100.0
        min: 0.0
        max: 1000.0
        unit: Hz
        decimal: 1
        reboot_required: true
      SIM_SRV_FB_LAT:
        description:
          short: Tilt servo feedback delay
          long: "Time from the measurement to its delivery (bus and servo processing)."
        type: float
        default: 0.005
        min: 0.0
        max: 0.1
        unit: s
        decimal: 4
        reboot_required: true
      SIM_SRV_FB_NOISE:
        description:
          short: Tilt servo feedback noise
          long: "Standard deviation of the white noise on each measured tilt angle."
        type: float
        default: 0.001
        min: 0.0
        max: 0.1
        unit: rad
        decimal: 4
        reboot_required: true
      SIM_SRV_FB_RES:
        description:
          short: Tilt servo feedback resolution
          long: "Quantisation step of the measured tilt angle (2 pi / 4096: a 12-bit encoder). 0: none."
        type: float
        default: 0.00153
        min: 0.0
        max: 0.1
        unit: rad
        decimal: 5
        reboot_required: true
      SIM_VIB_ACC:
        description:
          short: Rotor vibration, acceleration
          long: "Acceleration amplitude each rotor's imbalance puts on the IMU at full speed (scales with speed squared), in the rotor plane at the rotor frequency; the IMU integrates it like a real one."
        type: float
        default: 0.5
        min: 0.0
        max: 50.0
        unit: m/s^2
        decimal: 3
        reboot_required: true
      SIM_VIB_GYR:
        description:
          short: Rotor vibration, angular rate
          long: "Angular-rate amplitude of each rotor's imbalance at full speed (scales with speed squared)."
        type: float
        default: 0.005
        min: 0.0
        max: 1.0
        unit: rad/s
        decimal: 4
        reboot_required: true
