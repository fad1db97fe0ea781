module_name: commander
param_prefix: COM_
parameters:
  - group: Commander
    definitions:
      COM_RC_LOSS_T:
        description:
          short: RC loss timeout
          long: No usable manual_control_setpoint (valid, finite, in range) for this long means RC lost.
        type: float
        default: 0.5
        min: 0.1
        max: 10.0
        unit: s
        decimal: 2
      COM_RCL_LAND_T:
        description:
          short: Hold time after RC loss before landing
          long: RC loss failsafe holds position at once, then lands after this time unless the RC returns.
        type: float
        default: 5.0
        min: 0.0
        max: 300.0
        unit: s
        decimal: 1
      COM_RCL_OFFB:
        description:
          short: Offboard is exempt from the RC loss failsafe
          long: When set, RC loss does not interrupt offboard mode while offboard setpoints keep coming.
        type: bool
        default: false
      COM_VIS_LOSS_T:
        description:
          short: Vision loss timeout
          long: >-
            vehicle_visual_odometry older than this (after it was seen once) means vision lost:
            the descend failsafe (level attitude, slow descent) engages.
        type: float
        default: 0.3
        min: 0.05
        max: 5.0
        unit: s
        decimal: 2
      COM_VIS_REC_T:
        description:
          short: Vision recovery time
          long: Vision and the position estimate must be good this long before the descend failsafe ends.
        type: float
        default: 1.0
        min: 0.0
        max: 30.0
        unit: s
        decimal: 2
      COM_POS_STALE_T:
        description:
          short: Position estimate timeout
          long: vehicle_local_position older than this counts as lost (arming check and descend failsafe).
        type: float
        default: 0.5
        min: 0.05
        max: 5.0
        unit: s
        decimal: 2
      COM_OF_LOSS_T:
        description:
          short: Offboard setpoint timeout
          long: Offboard mode needs an offboard_trajectory_setpoint within this time; else hold.
        type: float
        default: 0.5
        min: 0.05
        max: 10.0
        unit: s
        decimal: 2
      COM_CHAIN_T:
        description:
          short: Control chain silence timeout
          long: >-
            While armed, the controller's vehicle_thrust_setpoint or the allocator's
            actuator_motors older than this (once seen) means the actuators are no longer
            commanded (a module stopped or hung): flight termination (disarm, motors off), with
            the silent link named. All rotors failed terminates the flight too.
        type: float
        default: 0.3
        min: 0.05
        max: 5.0
        unit: s
        decimal: 2
      COM_DISARM_LAND:
        description:
          short: Auto-disarm delay after landing
          long: Disarm when landed this long after a flight. 0 disables.
        type: float
        default: 2.0
        min: 0.0
        max: 60.0
        unit: s
        decimal: 1
      COM_DISARM_PRFLT:
        description:
          short: Auto-disarm delay when not taking off
          long: Disarm when armed this long without taking off. 0 disables.
        type: float
        default: 10.0
        min: 0.0
        max: 300.0
        unit: s
        decimal: 1
      COM_TKO_ALT:
        description:
          short: Default takeoff altitude
          long: Above the arming point, used when NAV_TAKEOFF param7 is NaN or takeoff is selected as a mode.
        type: float
        default: 1.5
        min: 0.2
        max: 50.0
        unit: m
        decimal: 2
      COM_TKO_ACC:
        description:
          short: Takeoff acceptance
          long: Takeoff is complete (switch to hold) within this of the target altitude.
        type: float
        default: 0.1
        min: 0.01
        max: 1.0
        unit: m
        decimal: 2
      COM_LND_VZ:
        description:
          short: Land detector vertical speed limit
          long: Vertical speed below this counts as still.
        type: float
        default: 0.25
        min: 0.05
        max: 2.0
        unit: m/s
        decimal: 2
      COM_LND_VXY:
        description:
          short: Land detector horizontal speed limit
          long: Horizontal speed below this counts as still.
        type: float
        default: 0.3
        min: 0.05
        max: 2.0
        unit: m/s
        decimal: 2
      COM_LND_ALT:
        description:
          short: Land detector height limit
          long: >-
            Height above the arming point below which the vehicle may be landed (ignored while
            landing or descending, so touchdown on a raised surface is detected).
        type: float
        default: 0.2
        min: 0.02
        max: 5.0
        unit: m
        decimal: 2
      COM_LND_TRIG:
        description:
          short: Land detector trigger time
          long: Still and low for this long means landed.
        type: float
        default: 1.0
        min: 0.1
        max: 10.0
        unit: s
        decimal: 2
      COM_ARM_RETR_T:
        description:
          short: Failsafe descent wait for the arm to retract
          long: >-
            A failsafe descent or landing (vision lost, RC lost, battery critical) while the probe
            pushes on the wall holds position until the arm is off the wall (ndt_mission aborts
            and retracts), then backs the vehicle off (COM_BACKOFF_D), then descends. A retract
            that never completes still descends after this time. Emergency battery does not wait.
        type: float
        default: 4.0
        min: 0.0
        max: 30.0
        unit: s
        decimal: 1
      COM_ARM_STALE_T:
        description:
          short: Arm chain silence timeout
          long: >-
            arm_status (arm_controller) or ft_sensor_wrench (ft_sensor) older than this, once
            seen, while the last fresh arm_status showed the probe on the wall: nothing can
            retract the probe, so the vehicle backs off the wall (COM_BACKOFF_D) and holds.
        type: float
        default: 0.3
        min: 0.05
        max: 5.0
        unit: s
        decimal: 2
      COM_BACKOFF_D:
        description:
          short: Back-off distance from the wall
          long: >-
            How far a failsafe moves the hold target against the probe's approach axis
            (horizontal part, from the last arm_status in contact). 0: hold without moving.
        type: float
        default: 0.6
        min: 0.0
        max: 2.0
        unit: m
        decimal: 2
      COM_BACKOFF_V:
        description:
          short: Back-off speed
          long: Horizontal speed of the back-off.
        type: float
        default: 0.3
        min: 0.05
        max: 1.0
        unit: m/s
        decimal: 2
      COM_LOW_BAT_ACT:
        description:
          short: Battery failsafe action
          long: >-
            0: warnings only. 1: at the critical level land once the arm is off the wall
            (COM_ARM_RETR_T), at the emergency level land at once. At the low level ndt_mission
            refuses new cycles and ends a running one (NDT_BAT_WARN, NDT_BAT_MIN) either way.
            (PX4's parameter of this name also offers return modes; omnindt has no return.)
        type: int32
        default: 1
        min: 0
        max: 1
      COM_BAT_LOW_THR:
        description:
          short: Battery low level
          long: Remaining capacity below this is the low level (PX4 BAT_LOW_THR). The driver's warning counts too.
        type: float
        default: 0.15
        min: 0.05
        max: 0.5
        unit: norm
        decimal: 2
      COM_BAT_CRIT_THR:
        description:
          short: Battery critical level
          long: Remaining capacity below this is the critical level (PX4 BAT_CRIT_THR).
        type: float
        default: 0.07
        min: 0.02
        max: 0.4
        unit: norm
        decimal: 2
      COM_BAT_EMRG_THR:
        description:
          short: Battery emergency level
          long: Remaining capacity below this is the emergency level (PX4 BAT_EMERGEN_THR).
        type: float
        default: 0.03
        min: 0.01
        max: 0.3
        unit: norm
        decimal: 2
