#pragma once
// Horizontal wind from the body drag (PX4's multirotor drag model, inverted), for a vehicle whose
// rotors push in any direction. Pure library: plain inputs and outputs, no bus, no allocation.
//
// The external specific force is what the accelerometer measures minus what the rotors produce
// minus the arm's known reaction on the body (its feed-forward: contact and link motion):
//   s_ext = f_accel - (F_rotor + F_arm) / m                     (body FRD)
// Along body x and y it is the drag on the air-relative velocity v (PX4's model, per axis):
//   s_drag = -(rho / (2 BCOEF)) v |v| - MCOEF v
// which is inverted for v. With no vertical wind, v_air = Rᵀ (v_ground - w) gives two linear
// equations in the wind w = (north, east): one measurement of w per update, with a variance that
// follows the slope of the drag curve (near zero airspeed the drag is flat and the measurement
// weak). A two-state Kalman filter (random-walk wind) smooths it.
//
// The wall's force is not wind: while the probe is loaded (and for `loaded_holdoff_s` after), and
// on the ground, nothing is fused: the estimate is held and its variance grows with the process
// noise (bounded by max_variance). Limits: no vertical wind, one air density (ISA sea level unless
// configured), the rotor force is the allocator's (a thrust-constant or servo error reads as
// wind: ~0.04 m/s² of force error ≈ 1 m/s at low airspeed with the default coefficients).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>

#include "util/Expected.hpp"

namespace omnindt::estimator {

struct DragModel {
  double bcoef_x_kg_m2{100.0};   ///< ballistic coefficient along body x (PX4 EKF2_BCOEF_X) [kg/m²]; 0: no quadratic term
  double bcoef_y_kg_m2{100.0};   ///< along body y (EKF2_BCOEF_Y) [kg/m²]
  double mcoef_1_s{0.15};        ///< rotor momentum drag (EKF2_MCOEF) [1/s]
  double air_density_kg_m3{1.225};
  // Specific drag force on the body axis for air-relative velocity v (signed) [m/s²].
  double specificForce(int axis, double v) const;
  // Its inverse: the air-relative velocity that produces specific drag force s [m/s]; and the
  // slope |ds/dv| there [1/s].
  double airVelocity(int axis, double s) const;
  double slope(int axis, double v) const;
};

struct WindEstimatorConfig {
  double mass_kg{6.4};
  DragModel drag{};
  double drag_noise_m_s2{0.1};     ///< std of the specific-force residual per update (model error, vibration) [m/s²]
  double process_noise{0.2};       ///< wind random walk [m/s/√s]
  double initial_std_m_s{5.0};     ///< before the first fit [m/s]
  double max_variance{100.0};      ///< held variance bound [(m/s)²]
  double loaded_holdoff_s{1.0};    ///< after the probe unloads, the base settles: still held [s]
  double airborne_holdoff_s{2.0};  ///< after take-off (ground contact, spool-up): held [s]
  double max_tilt_rad{0.6};        ///< beyond this the two body axes no longer see the horizontal wind
};
Status validate(const WindEstimatorConfig &config);

struct WindInput {
  std::uint64_t time_us{0};
  Eigen::Vector3d specific_force_body{Eigen::Vector3d::Zero()};  ///< accelerometer minus bias, mean over the interval [m/s²]
  Eigen::Quaterniond attitude{Eigen::Quaterniond::Identity()};   ///< body -> NED
  Eigen::Vector3d velocity_ned{Eigen::Vector3d::Zero()};         ///< ground velocity [m/s]
  Eigen::Vector3d rotor_force_body{Eigen::Vector3d::Zero()};     ///< rotors' force (allocator), mean over the interval [N]
  Eigen::Vector3d arm_force_body{Eigen::Vector3d::Zero()};       ///< the arm's feed-forward force on the body [N]
  bool probe_loaded{false};  ///< the probe pushes on something: its force is not wind
  bool airborne{false};
};

struct WindEstimate {
  std::uint64_t time_us{0};
  Eigen::Vector2d wind_ne{Eigen::Vector2d::Zero()};  ///< [m/s]
  Eigen::Matrix2d covariance{Eigen::Matrix2d::Zero()};
  Eigen::Vector2d innovation{Eigen::Vector2d::Zero()};  ///< last measured - predicted wind, NE [m/s]
  Eigen::Vector2d air_velocity_body{Eigen::Vector2d::Zero()};  ///< from the drag, body x y [m/s]
  bool fitted{false};   ///< at least one measurement fused since reset
  bool frozen{true};    ///< the last update fused nothing
  std::uint32_t fused{0}, skipped{0};  ///< counts: fused; non-finite, time-reversed or too tilted
  double speed() const { return wind_ne.norm(); }
};

class WindEstimator {
 public:
  explicit WindEstimator(const WindEstimatorConfig &config = {});
  // Refused (nothing changes) when invalid.
  Status setConfig(const WindEstimatorConfig &config);
  const WindEstimatorConfig &config() const { return config_; }
  void reset();
  // One step: predicts to in.time_us and fuses the drag measurement unless held. Non-finite or
  // time-reversed input is skipped (counted) and changes nothing but the time.
  const WindEstimate &update(const WindInput &in);
  const WindEstimate &estimate() const { return est_; }

 private:
  void predict(double dt);
  WindEstimatorConfig config_;
  WindEstimate est_;
  double held_until_s_{0.0};
  bool was_airborne_{false};
};

}  // namespace omnindt::estimator
