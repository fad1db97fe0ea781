#pragma once

// Parallel force-impedance interaction controller of the NDT arm (the reference law):
//   u_q = J⁺ ( S_v ( M_a⁻¹ (M_a S_v⁺ ẍ_D + K_Da S_v⁺ ė + K_Pa S_v⁺ e − S_v⁺ F_ext) ) − J̇q̇ )
//   u_f = J⁺ (I − S_v S_v⁺) C S_f (K_Pf S_f⁺ e_F − K_Df λ̇),   u = u_q + u_f
// and joint position commands by double integration of u (the servos are position controlled).
//
// Frames and signs
//  - Task frame = desired tool pose; its x axis is the approach direction (towards the surface).
//    e = x_D − x, ė = ẋ_D − ẋ in the task frame (orientation error: rotation vector of R_D Rᵀ).
//  - Input wrench: the compensated F/T wrench = what the environment exerts on the tool,
//    [force; moment about the F/T origin] in the F/T frame. F_ext in the law is its opposite,
//    the wrench the tool exerts on the environment (that is the sign that makes the impedance
//    yield), moved to the tool tip and expressed in the task frame. λ = S_f⁺ F_ext is the
//    contact force (> 0 when pushing), e_F = F_D − λ.
//  - The K_Df term acts on the rate of the *measured* force (−K_Df·dλ/dt), so it damps and the
//    force setpoint ramps cause no derivative kick.
// Phases: Approach = impedance in all six directions (S_v = I) with force feedback; Contact =
// the parallel law; the switch blends the two task accelerations over blend_time_s; Retract ramps
// F_D down at force_release_rate_n_s and, once the force has followed, blends back. A contact loss (force gone after contact was
// made) drops to Approach holding the approach-axis position where contact was lost. A contact
// wrench above the abort limits latches an abort that backs off like Retract.
// Discretisation: the impedance is evaluated implicitly (backward Euler consistent with the
// semi-implicit double integrator), stable at any rate; the force loop gain is scheduled,
// C_xx = force_loop_gain / k̂_e, from a secant estimate of the contact stiffness made while the
// contact loads up (then frozen until the next contact). On a hovering base k̂_e is the wall in
// series with the vehicle's position loop; the output contact_force_rate_n_s (k̂_e times the commanded
// approach velocity) lets the module lead the vehicle's reaction feed-forward so that it yields little.
// Limits: ideal position servos assumed (kinematics from the command state, not the measured
// joints); the F_ext term of the approach impedance is explicit, so approach impacts on stiff
// surfaces (k_e·dt²/M_x ≳ 1) must happen in the Contact phase. Allocation-free per cycle.

#include <cstdint>
#include <string>
#include <string_view>

#include "arm/ArmModel.hpp"
#include "arm/DampedPseudoInverse.hpp"

namespace omnindt::arm {

enum class InteractionPhase : uint8_t { Approach = 0, Contact = 1, Retract = 2 };

// Parameters (the module fills this from its parameters). Task-frame axes x y z rx ry rz.
struct InteractionConfig {
  double dt{0.004};                                                                        // control period [s] (250 Hz)
  Vector6 impedance_mass{(Vector6() << 0.5, 0.5, 0.5, 0.001, 0.001, 0.001).finished()};    // M_a [kg | kg m²]
  Vector6 impedance_damping{(Vector6() << 7.0, 7.0, 7.0, 0.2, 0.2, 0.2).finished()};       // K_Da [N s/m | N m s/rad]
  Vector6 impedance_stiffness{(Vector6() << 30.0, 30.0, 30.0, 0.1, 0.1, 0.1).finished()};  // K_Pa [N/m | N m/rad]
  double force_gain_p{0.25};                                                               // K_Pf [-]
  double force_gain_d{0.1};                                                                // K_Df [s]
  // Force-loop gain a = C_xx·k_e [1/s²·(N→m/s²)]: 100 gives ζ = 0.1·√a = 1, ω_n = 5 rad/s.
  double force_loop_gain{100.0};
  double stiffness_initial_n_m{1.0e4};  // k̂_e before any estimate [N/m]
  // k̂_e = secant (λ − λ_touch)/(x − x_touch) from the first sample above stiffness_min_force_n,
  // once the force has risen by stiffness_min_force_span_n, until λ reaches the freeze fraction of F_D
  // (and not before that first secant: a quick touch at a low F_D passes the fraction at once).
  double stiffness_min_force_n{0.05};       // [N]
  double stiffness_min_force_span_n{0.05};  // [N]
  double stiffness_freeze_fraction{0.8};    // [-]
  double stiffness_min_n_m{50.0};           // estimate clamp [N/m]
  double stiffness_max_n_m{2.0e5};          // estimate clamp [N/m]
  double stiffness_smoothing_s{0.03};       // time constant of the C_xx schedule (log k̂) [s]
  double force_rate_cutoff_hz{20.0};        // low-pass on dλ/dt [Hz]
  double approach_speed_limit_m_s{0.15};    // |ẋ| along the approach axis while force controlled [m/s]
  // In Contact before the first touch the force loop alone creeps from rest at C_xx·K_Pf·F_D
  // (1.35 mm/s² with the airframe's k̂ 1e5 and the mission's 0.6 N: 6 s for 2.5 cm, arriving at
  // 8 mm/s). It then moves at touch_speed toward the surface instead, reached at
  // touch_acceleration, until the touch (two samples above stiffness_min_force_n); 0 = off.
  double touch_speed_m_s{0.0};               // [m/s]
  double touch_acceleration_m_s2{0.02};      // [m/s²]
  double touch_stop_acceleration_m_s2{0.5};  // stops a recoil away from the surface before a re-touch [m/s²]
  // After force control is released, the approach-axis reference goes from where the arm is
  // back to the setpoint through a critically damped filter, at most at release_speed_m_s.
  double release_bandwidth_rad_s{4.0};     // [rad/s]
  double release_speed_m_s{0.05};          // [m/s]
  double blend_time_s{0.25};               // Approach -> Contact blend (smoothstep) [s]
  double release_blend_time_s{0.5};        // Contact -> Approach blend once Retract has released the force [s]
  double force_rise_rate_n_s{20.0};        // F_D ramp when entering contact [N/s]
  double force_release_rate_n_s{2.0};      // F_D ramp down in Retract [N/s]
  double contact_force_n{0.5};             // contact flag threshold on λ [N]
  double contact_loss_force_n{0.2};        // below this after contact was made ... [N]
  double contact_loss_time_s{0.02};        // ... for this long: contact lost [s]
  double contact_loss_blend_time_s{0.05};  // blend to Approach on contact loss [s]
  // A loss within retouch_window_s of the first touch is a bounce off the surface, not a surface
  // gone (a stiff wall or a base moving toward it throws the probe back): the law stays in Contact
  // and touches again, F_D restarting from 0 and at half the touch speed, at most max_retouches
  // times per Contact request and no further than retouch_travel_m past where it bounced; then, or
  // for any later loss, the loss latches as above.
  double retouch_window_s{0.5};            // [s]
  int max_retouches{2};                    // 0 = every loss latches
  double retouch_travel_m{0.01};           // [m]
  double abort_force_n{15.0};              // |force| on the tool above this latches an abort [N]
  double abort_torque_nm{1.5};             // |moment| at the tip above this latches an abort [N m]
  double gain_filter_time_s{0.2};          // time constant of live gain changes [s]
  // Weights of the least-squares J⁺ in the task frame: the 5-DoF arm cannot follow all six
  // directions, and the residual must not leak into the force axis.
  Vector6 task_weights{(Vector6() << 100.0, 1.0, 1.0, 1.0, 1.0, 1.0).finished()};
  double singular_threshold{0.02};      // σ_min below which the pseudo-inverse is damped [-]
  double max_damping{0.05};             // damping ρ at σ_min = 0 [-]
  // The arm never steps to a pose whose σ_min is below this and smaller than where it is: a wall
  // out of reach (the base pushed away) is chased to here, not into the stretch singularity,
  // where even the damped inverse gains ~1/(2ρ) and the joint commands chatter [-].
  double reach_singular_value{0.1};
  double joint_limit_margin_rad{0.02};  // stay this far inside the URDF position limits [rad]
  bool implicit_impedance{true};        // false: explicit (semi-implicit Euler) reference, for tests
};

// Refused with the first problem found.
Status validate(const InteractionConfig &config);

struct InteractionSetpoint {
  Pose desired_tool{Pose::Identity()};            // desired tool pose in base; defines the task frame
  Vector6 desired_velocity{Vector6::Zero()};      // ẋ_D, task frame [m/s | rad/s]
  Vector6 desired_acceleration{Vector6::Zero()};  // ẍ_D, task frame [m/s² | rad/s²]
  double desired_force_n{3.5};                    // F_D along the approach axis [N] (≥ 0)
  InteractionPhase requested{InteractionPhase::Approach};
  // A move in free air away from the wall (the home pose, a retract): the approach impedance then
  // never yields to a force that pulls the probe forward along its axis; it still gives way to
  // the wall pushing it back (a vehicle pressing its stowed probe on a wall is eased) and to side
  // forces. An F/T bias (K = ARM_KPA_T 30 N/m turns a phantom 5 N into 17 cm) must not draw the
  // probe into the wall.
  bool back_off_only{false};
};

struct InteractionInput {
  Vector6 ft_wrench{Vector6::Zero()};            // environment on tool, F/T frame, moment about F/T origin
  bool ft_valid{false};                          // from the F/T processing (fresh, finite, not saturated)
  // The F/T processing's continuous force deadband t (FTS_DB_F): each channel reads |x| − t, so a
  // push reads t light and the arm would press t harder than asked. The push along the approach
  // axis is restored above the band, continuously (p + min(p, t) for p > 0); the rest of the
  // wrench keeps the deadband, which keeps free-air noise out of the approach impedance.
  double ft_force_deadband_n{0.0};
  Eigen::Vector3d gravity_base{0.0, 0.0, 9.81};  // gravity acceleration in the arm base [m/s²]
};

struct InteractionOutput {
  JointVector position{JointVector::Zero()};      // joint position setpoints [rad]
  JointVector velocity{JointVector::Zero()};      // [rad/s]
  JointVector acceleration{JointVector::Zero()};  // u_tot actually applied [rad/s²]
  bool hold{true};                                // input rejected: command held
  std::string_view hold_reason{"not initialised"};
  InteractionPhase phase{InteractionPhase::Approach};
  double blend{0.0};                 // 0 = approach impedance, 1 = parallel law (after smoothstep)
  double force_setpoint_n{0.0};      // ramped F_D [N]
  double contact_force_n{0.0};       // λ [N]
  double force_error_n{0.0};         // e_F [N]
  bool contact{false};
  bool contact_lost{false};            // latched until the next Contact request
  int retouches{0};                    // bounces at the first touch re-touched in this Contact request
  bool aborted{false};                 // over-force abort latched (behaves as Retract) until clearAbort()
  double stiffness_estimate_n_m{0.0};  // k̂_e [N/m]
  double compliance{0.0};              // C_xx in use
  // Predicted rate of λ from the commanded motion, k̂_e·ẋ_x (task-frame approach velocity after
  // this step), while in contact; 0 otherwise. Smooth and ahead of the measured force (no servo,
  // F/T filter or differentiation lag): the module uses it to lead the reaction feed-forward.
  double contact_force_rate_n_s{0.0};   // [N/s]
  double smallest_singular_value{0.0};
  bool reach_limited{false};  // this step was refused at reach_singular_value: the arm stays where it is
  Pose tool_pose{Pose::Identity()};
  Vector6 task_error{Vector6::Zero()};                      // e, task frame
  Vector6 contact_wrench_task{Vector6::Zero()};             // F_ext (tool on environment), task frame, at tip
  Vector6 base_reaction{Vector6::Zero()};                   // arm on airframe, base frame, moment about base origin
  Eigen::Vector3d center_of_mass{Eigen::Vector3d::Zero()};  // the arm's CoM, base frame (commanded joints)
};

class InteractionController {
public:
  InteractionController(const ArmModel &model, const InteractionConfig &config);

  // Live parameter change: gains move to the new values through a first-order filter
  // (no step); dt and thresholds apply at once. Refused (the reason, and the config kept) when invalid.
  Status setConfig(const InteractionConfig &config);
  const InteractionConfig &config() const { return target_; }

  // Start (or resync) from measured joint positions; velocity state zeroed.
  void reset(const JointVector &measured_position);

  void clearAbort() { aborted_ = false; }

  // One control step. Non-finite input, an invalid F/T flag or a bad setpoint hold the command.
  const InteractionOutput &update(const InteractionSetpoint &setpoint, const InteractionInput &input);
  const InteractionOutput &output() const { return out_; }

private:
  struct Gains {
    Vector6 mass, damping, stiffness;
    double force_p, force_d, loop_gain;
  };
  // What one step measures, in the task frame (the frame of the desired tool pose).
  struct TaskMeasurement {
    Eigen::Matrix3d r_task;     // task frame in base
    Eigen::Vector3d tip;        // tool tip, base [m]
    Vector6 error;              // e: pose error
    Vector6 velocity;           // tool velocity
    Vector6 error_rate;         // ė = ẋ_D − ẋ
    Vector6 contact_base;       // environment on tool, base frame, moment about the tip
    Vector6 contact_wrench;     // F_ext: tool on environment, task frame, at the tip
    double lambda;              // λ: contact force along the approach axis [N]
    double approach_position;   // tip along the approach axis [m]
  };
  // The task-space acceleration of one step and the law's values the output reports.
  struct TaskCommand {
    Vector6 acceleration;  // ẍ commanded, task frame
    double blend_weight;   // smoothstep of the phase blend: 0 approach impedance, 1 parallel law
    double compliance;     // C_xx in use
  };
  static Gains gainsOf(const InteractionConfig &c);
  const InteractionOutput &hold(std::string_view reason);
  // The steps of update(), in order.
  std::string_view inputRefusal(const InteractionSetpoint &sp, const InteractionInput &in) const;  // empty: OK
  void filterGains();
  TaskMeasurement measureInTaskFrame(const InteractionSetpoint &sp, const InteractionInput &in,
                                     const Kinematics &kin) const;
  void learnContact(const InteractionSetpoint &sp, const TaskMeasurement &m);
  void updateStiffnessEstimate(double approach_position, double lambda);
  InteractionSetpoint withAbort(const InteractionSetpoint &sp, const Vector6 &contact_wrench);
  void updatePhase(const InteractionSetpoint &sp, double lambda, double approach_position);
  void startTouch(double force_setpoint);
  void loseContact(double blend_rate);
  Vector6 approachAxisError(const InteractionSetpoint &sp, const TaskMeasurement &m, InteractionPhase phase_before);
  TaskCommand taskAcceleration(const InteractionSetpoint &sp, const TaskMeasurement &m,
                               const Vector6 &e_approach) const;
  PseudoInverseResult weightedPseudoInverse(const Eigen::Matrix3d &r_task, const Kinematics &kin) const;
  JointVector integrateWithinJointLimits(const JointVector &u, const Eigen::Matrix3d &r_task, double sigma_now);
  double taskSingularValue(const Eigen::Matrix3d &r_task, const JointVector &q) const;
  Jacobian weightedTaskJacobian(const Eigen::Matrix3d &r_task, const Jacobian &jacobian) const;
  void writeOutput(const InteractionInput &in, const Kinematics &kin, const TaskMeasurement &m,
                   const TaskCommand &command, const JointVector &applied, double smallest_singular_value);

  const ArmModel &model_;
  InteractionConfig target_;
  Gains gains_;
  bool initialised_{false};
  PlantEvaluation plant_{};  // the reaction and CoM pass of the last step
  JointVector q_{JointVector::Zero()};
  JointVector qd_{JointVector::Zero()};
  bool reach_limited_{false};
  InteractionPhase phase_{InteractionPhase::Approach};
  InteractionPhase last_requested_{InteractionPhase::Approach};
  double blend_{0.0};
  double blend_rate_{0.0};
  double force_setpoint_n_{0.0};
  bool contact_made_{false};
  double contact_age_s_{0.0};       // since contact_made_ was set in this touch [s]
  int retouches_{0};
  double bounce_position_m_{0.0};   // approach-axis position of the last bounce [m]
  bool force_released_{false};
  bool aborted_{false};
  bool contact_lost_{false};
  double loss_timer_s_{0.0};
  bool hold_approach_position_{false};
  double held_approach_position_m_{0.0};
  double held_approach_rate_m_s_{0.0};
  bool have_previous_{false};
  double previous_lambda_n_{0.0};
  double previous_approach_position_m_{0.0};
  double lambda_rate_n_s_{0.0};
  bool touch_recorded_{false};
  double touch_position_m_{0.0};
  double touch_force_n_{0.0};
  double stiffness_n_m_{0.0};          // latest least-squares estimate
  bool stiffness_frozen_{false};
  bool stiffness_measured_{false};     // a secant from this contact's touch point exists
  double scheduled_stiffness_n_m_{0.0}; // smoothed, used for C_xx
  InteractionOutput out_;
};

}  // namespace omnindt::arm
