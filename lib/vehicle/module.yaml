# The vehicle, described once (airframe files set these): geometry, rotor and servo constants,
# motor map, mass properties, the wrench normalisation of the thrust/torque setpoints, where the
# arm is bolted on and the battery carriage. Read by tilt_allocator (allocation geometry and
# limits), omni_control (mass, inertia, normalisation), the simulator and arm_sim (the plant,
# which deviates from this only through the explicit SIM_* error parameters) and the arm modules.
module_name: vehicle
param_prefix: VEH_
parameters:
  - group: Vehicle description
    definitions:
      VEH_FRAME:
        description:
          short: Tilt-rotor frame
          long: >-
            0: coaxial octa (4 arms at +-45/+-135 deg, one tilt servo per arm carrying a
            counter-rotating coaxial pair); 1: tilting hexa (6 arms, one rotor per tilt servo;
            allocator only, the simulator flies the octa).
        type: int32
        default: 0
        min: 0
        max: 1
        reboot_required: true
      VEH_ARM_LEN:
        description:
          short: Distance from the body centre to each tilt unit, in the body XY plane
          long: The reference octa has its tilt axes through (+-0.35, +-0.35) m, i.e. 0.49497 m.
        type: float
        default: 0.494975
        min: 0.05
        max: 3.0
        unit: m
        decimal: 3
      VEH_COAX_DZ:
        description:
          short: Half the vertical distance between the two rotors of a coaxial pair
          long: Upper rotor at z = -VEH_COAX_DZ, lower at +VEH_COAX_DZ (body FRD), at zero tilt.
        type: float
        default: 0.05
        min: 0.0
        max: 0.5
        unit: m
        decimal: 3
      VEH_COAX_EFF:
        description:
          short: Thrust efficiency of the lower rotor of a coaxial pair
          long: Lower rotors work in the upper rotor's wake; 1 means no loss.
        type: float
        default: 1.0
        min: 0.5
        max: 1.0
        decimal: 2
      VEH_ROTOR_KF:
        description:
          short: Rotor thrust coefficient k_f
          long: Thrust = k_f * omega^2.
        type: float
        default: 9.84e-6
        min: 1.0e-8
        max: 1.0e-3
        unit: N/(rad/s)^2
        decimal: 8
      VEH_ROTOR_KM:
        description:
          short: Rotor moment ratio k_m
          long: Drag torque about the rotor axis = k_m * thrust.
        type: float
        default: 0.016
        min: 0.0
        max: 0.2
        unit: m
        decimal: 4
      VEH_ROTOR_WMAX:
        description:
          short: Maximum rotor speed
          long: With k_f this sets the maximum thrust per rotor (11.9 N for the reference rotors).
        type: float
        default: 1100.0
        min: 10.0
        max: 10000.0
        unit: rad/s
        decimal: 1
      VEH_ROTOR_TMIN:
        description:
          short: Minimum thrust of a running rotor
          long: Idle thrust while armed; the allocator never commands less to a working rotor.
        type: float
        default: 0.0
        min: 0.0
        max: 5.0
        unit: N
        decimal: 2
      VEH_MOT_TAU_UP:
        description:
          short: Motor time constant, speeding up
          long: First-order response of rotor speed to its command while accelerating.
        type: float
        default: 0.0125
        min: 0.001
        max: 0.5
        unit: s
        decimal: 4
      VEH_MOT_TAU_DN:
        description:
          short: Motor time constant, slowing down
          long: First-order response while decelerating (no active braking).
        type: float
        default: 0.025
        min: 0.001
        max: 0.5
        unit: s
        decimal: 4
      VEH_MOT_MAP:
        description:
          short: What a motor command means
          long: >-
            0: thrust-linear (command = thrust / max thrust; the ESC linearises, omega = sqrt(u)
            omega_max); 1: speed-linear (command = omega / omega_max). The allocator writes and
            the (simulated) ESCs read commands with this one meaning.
        type: int32
        default: 0
        min: 0
        max: 1
      VEH_SRV_MIN:
        description:
          short: Tilt servo minimum angle
          long: Lower end of the servo range; servo command -1 maps to this angle.
        type: float
        default: -2.0
        min: -3.1416
        max: 0.0
        unit: rad
        decimal: 3
      VEH_SRV_MAX:
        description:
          short: Tilt servo maximum angle
          long: Upper end of the servo range; servo command +1 maps to this angle.
        type: float
        default: 2.0
        min: 0.0
        max: 3.1416
        unit: rad
        decimal: 3
      VEH_SRV_RATE:
        description:
          short: Tilt servo rate limit
          long: Largest tilt angle change per second (the allocator never commands more).
        type: float
        default: 3.141593
        min: 0.01
        max: 50.0
        unit: rad/s
        decimal: 3
      VEH_MASS:
        description:
          short: Vehicle mass
          long: Everything that flies, arm and batteries included (at their reference place).
        type: float
        default: 6.4
        min: 0.1
        max: 100.0
        unit: kg
        decimal: 3
      VEH_IXX:
        description:
          short: Vehicle inertia about body x
          long: About the centre of mass, arm at home and carriage at VEH_BAT_X0.
        type: float
        default: 0.29
        min: 0.001
        max: 100.0
        unit: kg m^2
        decimal: 4
      VEH_IYY:
        description:
          short: Vehicle inertia about body y
          long: About the centre of mass, arm at home and carriage at VEH_BAT_X0.
        type: float
        default: 0.29
        min: 0.001
        max: 100.0
        unit: kg m^2
        decimal: 4
      VEH_IZZ:
        description:
          short: Vehicle inertia about body z
          long: About the centre of mass, arm at home and carriage at VEH_BAT_X0.
        type: float
        default: 0.35
        min: 0.001
        max: 100.0
        unit: kg m^2
        decimal: 4
      VEH_FMAX_XY:
        description:
          short: Force at normalised thrust 1 along body x and y
          long: vehicle_thrust_setpoint.xyz[0..1] = F / VEH_FMAX_XY (per-axis scale of an omnidirectional frame).
        type: float
        default: 60.0
        min: 1.0
        max: 1000.0
        unit: N
        decimal: 1
      VEH_FMAX_Z:
        description:
          short: Force at normalised thrust 1 along body z
          long: vehicle_thrust_setpoint.xyz[2] = F / VEH_FMAX_Z; hover is -m g / VEH_FMAX_Z.
        type: float
        default: 100.0
        min: 1.0
        max: 1000.0
        unit: N
        decimal: 1
      VEH_MMAX_XY:
        description:
          short: Torque at normalised torque 1 about body x and y
          long: vehicle_torque_setpoint.xyz[0..1] = M / VEH_MMAX_XY.
        type: float
        default: 10.0
        min: 0.1
        max: 500.0
        unit: N m
        decimal: 2
      VEH_MMAX_Z:
        description:
          short: Torque at normalised torque 1 about body z
          long: vehicle_torque_setpoint.xyz[2] = M / VEH_MMAX_Z.
        type: float
        default: 10.0
        min: 0.1
        max: 500.0
        unit: N m
        decimal: 2
      VEH_ARM_X:
        description:
          short: Arm base position on the body, X
          long: Arm base frame origin in body FRD.
        type: float
        default: 0.1
        min: -1.0
        max: 1.0
        unit: m
        decimal: 4
      VEH_ARM_Y:
        description:
          short: Arm base position on the body, Y
          long: Arm base frame origin in body FRD.
        type: float
        default: 0.0
        min: -1.0
        max: 1.0
        unit: m
        decimal: 4
      VEH_ARM_Z:
        description:
          short: Arm base position on the body, Z
          long: Arm base frame origin in body FRD (positive is below the body origin).
        type: float
        default: 0.12
        min: -1.0
        max: 1.0
        unit: m
        decimal: 4
      VEH_ARM_ROLL:
        description:
          short: Arm base orientation on the body, roll
          long: Arm base frame in body FRD as roll-pitch-yaw (ZYX, as PX4 Euler angles).
        type: float
        default: 0.0
        min: -3.1416
        max: 3.1416
        unit: rad
        decimal: 4
      VEH_ARM_PITCH:
        description:
          short: Arm base orientation on the body, pitch
          long: Arm base frame in body FRD as roll-pitch-yaw (ZYX, as PX4 Euler angles).
        type: float
        default: 0.0
        min: -3.1416
        max: 3.1416
        unit: rad
        decimal: 4
      VEH_ARM_YAW:
        description:
          short: Arm base orientation on the body, yaw
          long: Arm base frame in body FRD as roll-pitch-yaw (ZYX, as PX4 Euler angles).
        type: float
        default: 0.0
        min: -3.1416
        max: 3.1416
        unit: rad
        decimal: 4
      VEH_BAT_MASS:
        description:
          short: Battery mass on the carriage
          long: The batteries ride on a belt-driven carriage along body X (part of VEH_MASS).
        type: float
        default: 1.75
        min: 0.0
        max: 20.0
        unit: kg
        decimal: 3
      VEH_BAT_X0:
        description:
          short: Carriage neutral position
          long: Body X of the carriage that balances the airframe with the arm in its home pose (ARM_HOME_Q*); where it parks.
        type: float
        default: -0.314
        min: -1.0
        max: 1.0
        unit: m
        decimal: 4
      VEH_BAT_Z:
        description:
          short: Carriage height
          long: Body Z of the battery centre of mass (FRD, negative is above the body origin).
        type: float
        default: -0.06
        min: -1.0
        max: 1.0
        unit: m
        decimal: 4
      VEH_BAT_XMIN:
        description:
          short: Carriage stroke, rear end
          long: Body X of the rearmost carriage position.
        type: float
        default: -0.45
        min: -1.0
        max: 1.0
        unit: m
        decimal: 4
      VEH_BAT_XMAX:
        description:
          short: Carriage stroke, front end
          long: Body X of the foremost carriage position.
        type: float
        default: 0.05
        min: -1.0
        max: 1.0
        unit: m
        decimal: 4
      VEH_BAT_RATE:
        description:
          short: Carriage speed limit
          long: Belt drive speed limit.
        type: float
        default: 0.25
        min: 0.01
        max: 2.0
        unit: m/s
        decimal: 4
