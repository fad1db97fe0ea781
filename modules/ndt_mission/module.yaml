module_name: ndt_mission
param_prefix: NDT_
parameters:
  - group: NDT mission
    definitions:
      NDT_RATE_HZ:
        description:
          short: "Mission step rate"
          long: "The state machine's period; the arm's force loop runs in arm_controller at ARM_RATE_HZ."
        type: int32
        default: 50
        min: 10
        max: 250
        unit: 'Hz'
      NDT_FD:
        description:
          short: "Measurement force F_D"
          long: "Force along the probe axis held during MEASURE. arm_controller clamps it to ARM_FD."
        type: float
        default: 3.5
        min: 0.1
        max: 15.0
        unit: 'N'
        decimal: 3
      NDT_F_TOUCH:
        description:
          short: "Approach force"
          long: "APPROACH commands this force: the force loop advances the probe until the first contact (from rest, or at ARM_V_TOUCH when set), then holds it. Must exceed ARM_F_CONTACT (the arm's contact flag) and not exceed NDT_FD. The first contact peaks well above it (measured on a 1e4 N/m wall from 2-3 cm: 5.2-5.5 N with 0.6 N, 5.8-8.1 N with 1.0 N), so keep it small."
        type: float
        default: 0.6
        min: 0.05
        max: 15.0
        unit: 'N'
        decimal: 3
      NDT_F_RATE:
        description:
          short: "Force ramp rate"
          long: "CONTACT ramps the force command from NDT_F_TOUCH to NDT_FD at this rate (also the re-seat ramps)."
        type: float
        default: 2.0
        min: 0.05
        max: 20.0
        unit: 'N/s'
        decimal: 3
      NDT_F_TOL:
        description:
          short: "Force tolerance"
          long: "|force - F_D| within this counts as seated, and a thickness sample taken outside it is not accepted."
        type: float
        default: 0.5
        min: 0.01
        max: 5.0
        unit: 'N'
        decimal: 3
      NDT_F_MAX:
        description:
          short: "Force limit"
          long: "Contact force above this (or the arm's latched over-force abort) ends the cycle: FORCE_LIMIT. Must exceed NDT_FD + NDT_F_TOL."
        type: float
        default: 8.0
        min: 0.5
        max: 30.0
        unit: 'N'
        decimal: 3
      NDT_F_LOSS:
        description:
          short: "Contact loss force"
          long: "After contact, a force below this for NDT_LOSS_T (or the arm's contact-lost flag) ends the cycle: CONTACT_LOST."
        type: float
        default: 0.2
        min: 0.0
        max: 5.0
        unit: 'N'
        decimal: 3
      NDT_LOSS_T:
        description:
          short: "Contact loss time"
          long: "See NDT_F_LOSS."
        type: float
        default: 0.1
        min: 0.0
        max: 5.0
        unit: 's'
        decimal: 3
      NDT_F_FREE:
        description:
          short: "Released force"
          long: "RETRACT is complete once the force is below this and the tip is back within NDT_POS_TOL of the latched pose."
        type: float
        default: 0.2
        min: 0.01
        max: 5.0
        unit: 'N'
        decimal: 3
      NDT_POS_TOL:
        description:
          short: "Retract position tolerance"
          long: "See NDT_F_FREE."
        type: float
        default: 0.01
        min: 0.001
        max: 0.2
        unit: 'm'
        decimal: 3
      NDT_RETR_TMO:
        description:
          short: "Retract timeout"
          long: "RETRACT not complete after this: HOME anyway (warning)."
        type: float
        default: 10.0
        min: 0.5
        max: 120.0
        unit: 's'
        decimal: 3
      NDT_STALE_T:
        description:
          short: "Input stale time"
          long: "arm_status, ft_sensor_wrench, vehicle_status, vehicle_odometry and the RC older than this are stale: a start is refused, a cycle ends (ARM_FAULT, FT_STALE, NOT_FLYING, VISION_LOSS)."
        type: float
        default: 0.2
        min: 0.02
        max: 5.0
        unit: 's'
        decimal: 3
      NDT_HOME_TMO:
        description:
          short: "Home timeout"
          long: "The arm not still at home after this: ARM_FAULT at the start of a cycle, a warning at its end."
        type: float
        default: 10.0
        min: 0.5
        max: 120.0
        unit: 's'
        decimal: 3
      NDT_STILL_V:
        description:
          short: "Still tip speed"
          long: "The tip moving slower than this counts as still (HOME settled, tare allowed)."
        type: float
        default: 0.005
        min: 0.0001
        max: 0.5
        unit: 'm/s'
        decimal: 3
      NDT_SETTLE_T:
        description:
          short: "Settle time"
          long: "Still this long: HOME is done, a tare may be requested."
        type: float
        default: 0.5
        min: 0.0
        max: 10.0
        unit: 's'
        decimal: 3
      NDT_PRIME_T:
        description:
          short: "Couplant dose"
          long: "PRIME runs the pump this long in free air; 0 skips PRIME (no pump)."
        type: float
        default: 1.0
        min: 0.0
        max: 30.0
        unit: 's'
        decimal: 3
      NDT_PUMP_TMO:
        description:
          short: "Pump timeout"
          long: "Beyond the dose, for couplant_pump_status to report it done: PUMP_FAILED (also when the pump reports empty)."
        type: float
        default: 2.0
        min: 0.1
        max: 30.0
        unit: 's'
        decimal: 3
      NDT_TARE_TRIES:
        description:
          short: "Tare tries"
          long: "A refused (arm moving, wrench noisy) or unanswered tare is retried this many times in all: then TARE_FAILED."
        type: int32
        default: 3
        min: 1
        max: 10
      NDT_TARE_TMO:
        description:
          short: "Tare try timeout"
          long: "Per try, waiting for the arm to be still included."
        type: float
        default: 3.0
        min: 0.2
        max: 30.0
        unit: 's'
        decimal: 3
      NDT_TOUCH_T:
        description:
          short: "Touch time"
          long: "The arm's contact flag held this long: first contact, APPROACH -> CONTACT."
        type: float
        default: 0.1
        min: 0.0
        max: 2.0
        unit: 's'
        decimal: 3
      NDT_APPR_TMO:
        description:
          short: "Approach timeout"
          long: "No contact after this: NO_CONTACT."
        type: float
        default: 15.0
        min: 0.5
        max: 120.0
        unit: 's'
        decimal: 3
      NDT_APPR_DIST:
        description:
          short: "Approach distance"
          long: "The tip travelled this far along the probe axis without contact: NO_CONTACT."
        type: float
        default: 0.25
        min: 0.01
        max: 1.0
        unit: 'm'
        decimal: 3
      NDT_SEAT_T:
        description:
          short: "Seat time"
          long: "At F_D, the force within NDT_F_TOL this long (pushing seats the gel): CONTACT -> MEASURE. 3 s lets the first contact's transient die out before the measurement window (SITL reference experiment: window force RMSE 0.12 N at 1 s, 0.07 N at 3 s)."
        type: float
        default: 3.0
        min: 0.0
        max: 30.0
        unit: 's'
        decimal: 3
      NDT_CONT_TMO:
        description:
          short: "Seat timeout"
          long: "Force not seated this long after the ramp: MEASURE anyway (warning; samples still need the force in tolerance)."
        type: float
        default: 10.0
        min: 0.5
        max: 120.0
        unit: 's'
        decimal: 3
      NDT_MEAS_N:
        description:
          short: "Samples required"
          long: "MEASURE completes when the accepted samples of the last NDT_MEAS_WIN seconds are at least this many and agree within NDT_MEAS_TOL."
        type: int32
        default: 5
        min: 1
        max: 100
      NDT_MEAS_WIN:
        description:
          short: "Measurement window"
          long: "See NDT_MEAS_N; the force and alignment statistics are taken over the same window."
        type: float
        default: 2.0
        min: 0.1
        max: 30.0
        unit: 's'
        decimal: 3
      NDT_F_SETTLE:
        description:
          short: "Settled force band of the window"
          long: "For the first NDT_F_SETTLE_T of MEASURE a contact force farther than this from F_D drops the samples accepted so far: the measurement window starts again, so that it holds a settled force only (the window is decided as it runs, never trimmed afterwards); after that, until NDT_MEAS_TMO, the window's force RMSE must be within a band widening to NDT_F_TOL (NDT_F_SETTLE_T). SITL calm sortie, worst window force RMSE: 0 (off) 0.120 N, 0.15 N 0.081 N. 0 = off."
        type: float
        default: 0.15
        min: 0.0
        max: 5.0
        unit: 'N'
        decimal: 3
      NDT_F_SETTLE_T:
        description:
          short: "Wait for a settled force"
          long: "How long MEASURE waits for a window of settled force (NDT_F_SETTLE restarts it). Then, until NDT_MEAS_TMO, a window completes only with its force RMSE about F_D within a band that widens linearly from NDT_F_SETTLE to NDT_F_TOL (in gusts the force never settles in the band; dropping the band at once took the window that starts right after the last unsettled force: SITL reference experiment in 5 m/s gusts, second window 0.326 N, widening 0.280 N). Below NDT_MEAS_TMO."
        type: float
        default: 5.0
        min: 0.0
        max: 120.0
        unit: 's'
        decimal: 3
      NDT_MEAS_TOL:
        description:
          short: "Sample agreement"
          long: "max - min of the window's accepted samples."
        type: float
        default: 0.1
        min: 0.0
        max: 5.0
        unit: 'mm'
        decimal: 3
      NDT_ECHO_MIN:
        description:
          short: "Minimum echo count"
          long: "Samples with fewer back-wall echoes are not accepted."
        type: int32
        default: 1
        min: 0
        max: 3
      NDT_MEAS_TMO:
        description:
          short: "Measurement timeout"
          long: "No stable reading after this: a re-seat (up to NDT_RESEATS), then NO_READING."
        type: float
        default: 10.0
        min: 0.5
        max: 120.0
        unit: 's'
        decimal: 3
      NDT_RESEATS:
        description:
          short: "Re-seats"
          long: "Re-seat attempts after a measurement timeout: the force ramps down by NDT_RESEAT_DF and back up to F_D, then MEASURE again."
        type: int32
        default: 2
        min: 0
        max: 10
      NDT_RESEAT_DF:
        description:
          short: "Re-seat force drop"
          long: "See NDT_RESEATS; below NDT_FD."
        type: float
        default: 1.0
        min: 0.0
        max: 10.0
        unit: 'N'
        decimal: 3
      NDT_DRIFT_MAX:
        description:
          short: "Base drift limit"
          long: "Vehicle displacement from where contact started, during CONTACT and MEASURE: BASE_DRIFT."
        type: float
        default: 0.05
        min: 0.005
        max: 1.0
        unit: 'm'
        decimal: 3
      NDT_BAT_MIN:
        description:
          short: "Battery minimum"
          long: "battery_status.remaining below this refuses a start and ends a cycle: LOW_BATTERY. No battery_status: not checked."
        type: float
        default: 0.15
        min: 0.0
        max: 0.99
        decimal: 3
      NDT_BAT_WARN:
        description:
          short: "Battery warning level"
          long: "battery_status.warning at or above this (1 LOW, 2 CRITICAL ...) counts as low battery; 0 ignores the warning."
        type: int32
        default: 1
        min: 0
        max: 4
      NDT_HOLD_T:
        description:
          short: "Arm hold time"
          long: "arm_status.hold this long (except for an untared F/T before the tare): ARM_FAULT."
        type: float
        default: 0.2
        min: 0.0
        max: 5.0
        unit: 's'
        decimal: 3
      NDT_REQ_FLY:
        description:
          short: "Require flight"
          long: "Start only while hovering (armed, in the air, position/hold/offboard mode, slower than NDT_HOVER_V, fresh estimate); 0 for bench use on the ground."
        type: bool
        default: true
      NDT_HOVER_V:
        description:
          short: "Hover speed"
          long: "See NDT_REQ_FLY."
        type: float
        default: 0.3
        min: 0.01
        max: 5.0
        unit: 'm/s'
        decimal: 3
      NDT_PT_RAD:
        description:
          short: "Same-point radius"
          long: "An RC start within this of where the last cycle started is the next cycle on that point; farther, a new point (id + 1)."
        type: float
        default: 0.5
        min: 0.0
        max: 10.0
        unit: 'm'
        decimal: 3
      NDT_REPORT_EN:
        description:
          short: "Write the inspection report"
          long: "Append each record as one JSON line to <workdir>/inspection/report.jsonl (or ndt_mission start -r <file>)."
        type: bool
        default: true
      NDT_LULL_WIND:
        description:
          short: "Sortie: lull wind speed"
          long: "Sortie: a wind estimate (topic wind) below this is a lull. A try that fails at or above it is not retried into the same gust at once: the vehicle waits at the standoff pose for a lull (NDT_LULL_WAIT) before the retry at the next re-seat offset (with NDT_DEFER_MAX > 0 the point is first deferred to after the other points). SITL 5 m/s gust over 400 s of the sortie: off 9/10 in 601 s, on 10/10 in 663 s. 0 = off (retry at once)."
        type: float
        default: 3.0
        min: 0.0
        max: 30.0
        unit: 'm/s'
        decimal: 2
      NDT_LULL_WAIT:
        description:
          short: "Sortie: wait for a lull"
          long: "Sortie: before retrying a point whose last try failed in wind (NDT_LULL_WIND), wait at most this long at the standoff pose for a lull, never beyond the plan's time budget or battery reserve; then try anyway. 0 = do not wait."
        type: float
        default: 30.0
        min: 0.0
        max: 600.0
        unit: 's'
        decimal: 1
      NDT_DEFER_MAX:
        description:
          short: "Sortie: deferrals per point"
          long: "Sortie: how often a point whose try failed in wind (NDT_LULL_WIND) may be sent to the end of the list, to come back after the other points at its next re-seat offset (the gust may have passed by then); 0 = retry in place after the lull wait. Off by default: in the SITL 5 m/s gust it cost time and readings (with NDT_LULL_WAIT 30 s: 9/10 in 854 s; without: 6/10 in 774 s; in place: 10/10 in 663 s) because the gust outlasted the first pass."
        type: int32
        default: 0
        min: 0
        max: 5
      NDT_PLAN_TMO:
        description:
          short: "Plan upload timeout"
          long: "An inspection plan uploaded in pieces (sortie_plan_chunk, e.g. over DDS with dds_plan_upload) that gets no piece for this long while pieces are missing is refused (sortie_plan_status REFUSAL_TIMEOUT); the companion has to send it again."
        type: float
        default: 5.0
        min: 0.5
        max: 120.0
        unit: 's'
        decimal: 1
