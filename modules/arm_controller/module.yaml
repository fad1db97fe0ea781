module_name: arm_controller
param_prefix: ARM_
parameters:
  - group: Arm interaction control
    definitions:
      ARM_RATE_HZ:
        description:
          short: "Interaction control rate"
          long: "The rotational impedance (M 0.001, K_D 0.2) has a pole near -200 rad/s: run at >= 250 Hz (the law is discretised implicitly)."
        type: int32
        default: 500
        min: 250
        max: 1000
        unit: 'Hz'
      ARM_MA_T:
        description:
          short: "Impedance mass, translation"
          long: "M_a of the reference experiment."
        type: float
        default: 0.5
        min: 0.001
        max: 100.0
        unit: 'kg'
        decimal: 4
      ARM_MA_R:
        description:
          short: "Impedance inertia, rotation"
          long: "Impedance inertia, rotation"
        type: float
        default: 0.001
        min: 1e-05
        max: 10.0
        unit: 'kg m^2'
        decimal: 4
      ARM_KPA_T:
        description:
          short: "Impedance stiffness, translation"
          long: "K_Pa."
        type: float
        default: 30.0
        min: 0.0
        max: 10000.0
        unit: 'N/m'
        decimal: 4
      ARM_KPA_R:
        description:
          short: "Impedance stiffness, rotation"
          long: "Impedance stiffness, rotation"
        type: float
        default: 0.1
        min: 0.0
        max: 100.0
        unit: 'N m/rad'
        decimal: 4
      ARM_KDA_T:
        description:
          short: "Impedance damping, translation"
          long: "K_Da."
        type: float
        default: 7.0
        min: 0.0
        max: 1000.0
        unit: 'N s/m'
        decimal: 4
      ARM_KDA_R:
        description:
          short: "Impedance damping, rotation"
          long: "Impedance damping, rotation"
        type: float
        default: 0.2
        min: 0.0
        max: 100.0
        unit: 'N m s/rad'
        decimal: 4
      ARM_KPF:
        description:
          short: "Force loop proportional gain"
          long: "K_Pf."
        type: float
        default: 0.25
        min: 0.0
        max: 10.0
        decimal: 4
      ARM_KDF:
        description:
          short: "Force loop derivative gain"
          long: "K_Df, on the rate of the measured force (damping)."
        type: float
        default: 0.1
        min: 0.0
        max: 10.0
        unit: 's'
        decimal: 4
      ARM_FD:
        description:
          short: "Desired contact force"
          long: "Used when arm_setpoint.force is NaN; arm_setpoint.force above it is clamped to it."
        type: float
        default: 3.5
        min: 0.0
        max: 15.0
        unit: 'N'
        decimal: 4
      ARM_C_GAIN:
        description:
          short: "Force loop gain C_xx k_e"
          long: "The compliance C_xx is this divided by the estimated contact stiffness: 100 gives zeta 1, omega_n 5 rad/s with K_Pf 0.25, K_Df 0.1."
        type: float
        default: 100.0
        min: 1.0
        max: 10000.0
        unit: '1/s^2'
        decimal: 4
      ARM_K_INIT:
        description:
          short: "Contact stiffness before an estimate"
          long: "Contact stiffness before an estimate"
        type: float
        default: 10000.0
        min: 50.0
        max: 200000.0
        unit: 'N/m'
        decimal: 4
      ARM_F_RISE:
        description:
          short: "Force setpoint rise rate"
          long: "F_D ramp when entering contact."
        type: float
        default: 20.0
        min: 0.01
        max: 100.0
        unit: 'N/s'
        decimal: 4
      ARM_F_REL:
        description:
          short: "Force setpoint release rate"
          long: "F_D ramp down in retract."
        type: float
        default: 2.0
        min: 0.01
        max: 100.0
        unit: 'N/s'
        decimal: 4
      ARM_BLEND_T:
        description:
          short: "Approach to contact blend time"
          long: "Approach to contact blend time"
        type: float
        default: 0.25
        min: 0.0
        max: 5.0
        unit: 's'
        decimal: 4
      ARM_V_APPR:
        description:
          short: "Approach speed limit under force control"
          long: "Approach speed limit under force control"
        type: float
        default: 0.15
        min: 0.001
        max: 1.0
        unit: 'm/s'
        decimal: 4
      ARM_V_TOUCH:
        description:
          short: "Touch speed"
          long: "In contact mode before the first touch the probe moves toward the surface at this speed (reached at 0.02 m/s^2); the force loop alone creeps from rest at ARM_C_GAIN / ARM_K_INIT x ARM_KPF x the force command (1.35 mm/s^2 with the mission's 0.6 N: 6 s for 2.5 cm, arriving at 8 mm/s); at 8 mm/s the probe arrives as fast as the creep did, in about half the time (calm sortie: APPROACH 5.8 -> 3.3 s, 313 -> 284 s). The omnindt airframe sets 0.008. The stiffness secant then reads more than the wall: at a quick touch the base recedes while the contact loads (~5 mm/s at 1e5 N/m), so k_hat is the wall in series with the base's inertia over the loading (6.3e3 and 6.9e3 N/m on 1e4 and 1e5 walls), which runs the force loop faster on a stiff wall. 0 = off (the creep)."
        type: float
        default: 0.0
        min: 0.0
        max: 0.1
        unit: 'm/s'
        decimal: 4
      ARM_RETOUCH:
        description:
          short: "Re-touches after a bounce"
          long: "A contact lost within 0.5 s of the first touch is a bounce off the surface (a stiff wall, or the base moving toward it, throws the probe back), not a surface gone: the arm stays in contact mode and touches again, the force command restarting from 0 and at half ARM_V_TOUCH, at most this many times per contact request and no further than 1 cm past where it bounced; after that, or for any later loss, the loss latches (the arm holds where it lost the wall until the next contact request). arm_status.retouches counts them. 0 = every loss latches."
        type: int32
        default: 2
        min: 0
        max: 10
      ARM_F_CONTACT:
        description:
          short: "Contact flag threshold"
          long: "Contact flag threshold"
        type: float
        default: 0.5
        min: 0.05
        max: 10.0
        unit: 'N'
        decimal: 4
      ARM_F_LOSS:
        description:
          short: "Contact loss threshold"
          long: "Below this for ARM_T_LOSS after contact: lost."
        type: float
        default: 0.2
        min: 0.0
        max: 10.0
        unit: 'N'
        decimal: 4
      ARM_T_LOSS:
        description:
          short: "Contact loss time"
          long: "Contact loss time"
        type: float
        default: 0.02
        min: 0.0
        max: 2.0
        unit: 's'
        decimal: 4
      ARM_F_ABORT:
        description:
          short: "Over-force abort"
          long: "Latched; backs off as in retract."
        type: float
        default: 15.0
        min: 0.5
        max: 100.0
        unit: 'N'
        decimal: 4
      ARM_M_ABORT:
        description:
          short: "Over-torque abort"
          long: "Over-torque abort"
        type: float
        default: 1.5
        min: 0.01
        max: 20.0
        unit: 'N m'
        decimal: 4
      ARM_GAIN_TAU:
        description:
          short: "Live gain change filter"
          long: "Time constant with which changed gains reach the law (no step)."
        type: float
        default: 0.2
        min: 0.0
        max: 10.0
        unit: 's'
        decimal: 4
      ARM_FT_TMO:
        description:
          short: "F/T wrench timeout"
          long: "An older ft_sensor_wrench holds the command."
        type: int32
        default: 20
        min: 2
        max: 1000
        unit: 'ms'
      ARM_SP_TMO:
        description:
          short: "Arm setpoint timeout"
          long: "An arm_setpoint in approach or contact mode older than this (by arrival; ndt_mission streams it at NDT_RATE_HZ) turns into a retract to its pose: the probe leaves the wall when its mission is gone. Only a streamed setpoint is watched (two samples within this time); one-off setpoints (the shell's, a script's) are not."
        type: int32
        default: 300
        min: 50
        max: 5000
        unit: 'ms'
      ARM_FF_PRED:
        description:
          short: "Feed-forward lead on the predicted contact force"
          long: "The contact part of the reaction feed-forward is advanced by this time using the contact force rate predicted from the commanded arm motion (k_hat times the approach-axis velocity): smooth and noise free, unlike ARM_FF_LEAD, which differentiates the measured wrench. It covers the F/T filter, control chain and rotor lag, so the hovering vehicle does not yield while the force rises and then drag the force back over seconds. The lead is bounded so that the predicted force stays within [0, max(F_D, lambda)]. SITL sweep (contact 1e2..1e5 N/m while hovering, 2 % settling): 0 -> 1.8/3.2/3.5/4.6 s; 0.015 -> 1.8/1.4/1.8/2.0 s; 0.02 -> 1.8/1.5/1.3/1.3 s; 0.035 -> 1.8/1.6/1.4/1.3 s; 0.05 -> 1.9/1.8/1.5/1.4 s (k_hat then overshoots the series stiffness). 0 = off."
        type: float
        default: 0.02
        min: 0.0
        max: 0.2
        unit: 's'
        decimal: 4
      ARM_OFS_READY:
        description:
          short: "Contact load at which the arm starts measuring the base"
          long: "arm_contact_offset (the vehicle's motion along the contact normal measured by the arm: measured extension plus the compression lambda/k_hat) is valid only while the contact force stays within (1 - this) F_D of F_D, and takes its reference once it has stayed there 0.3 s while pushing (a damped surface still creeps in at constant force). Outside the band (loading, a bounce, an F/T fault) omni_control flies on the estimate again (OC_CONT_ARM)."
        type: float
        default: 0.9
        min: 0.1
        max: 1.0
        decimal: 2
      ARM_FF_LEAD:
        description:
          short: "Feed-forward lead time"
          long: "The reaction feed-forward is advanced by this time (rate of the wrench, low-passed at 10 Hz) to make up for the F/T filter, control chain and rotor lag; 0 = plain feed-forward. SITL sweep (contact 1e2..1e5 N/m while hovering): 0.02 s cuts the 1e3 N/m settling from 3.2 to 1.4 s and 1e5 from 4.6 to 3.4 s; 0.035 s loses the 1e5 contact, 0.05 s goes unstable at 1e4. Off by default until tuned on the vehicle."
        type: float
        default: 0.0
        min: 0.0
        max: 0.2
        unit: 's'
        decimal: 4
