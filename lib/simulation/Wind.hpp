#pragma once
// Wind at the vehicle (world NED): mean + first-order Gauss-Markov turbulence per axis (the
// low-order Dryden shape: exponential autocorrelation, exact discretisation) + scheduled gusts.
// Limits: uniform field (no spatial gradient, no rotational turbulence), seeded and deterministic.

#include "simulation/Random.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace omnindt::sim {

/// A discrete gust: zero before start_s, smooth (1 - cos) ramps of ramp_s at both ends, full
/// velocity in between, zero after start_s + duration_s. Added to the mean wind.
struct Gust {
  double start_s{0.0};
  double duration_s{1.0};
  double ramp_s{0.25};  ///< clamped to duration_s / 2
  Eigen::Vector3d velocity_m_s{Eigen::Vector3d::Zero()};  ///< world NED
};

struct WindParams {
  Eigen::Vector3d mean_m_s{Eigen::Vector3d::Zero()};            ///< world NED (air moving towards)
  Eigen::Vector3d turbulence_sigma_m_s{Eigen::Vector3d::Zero()};  ///< per-axis standard deviation
  double turbulence_correlation_s{2.0};  ///< L/V of Dryden; exponential autocorrelation time
  std::vector<Gust> gusts;
  std::uint64_t seed{1};
};

class WindModel {
public:
  explicit WindModel(const WindParams& params = {});

  /// Restarts the turbulence from the seed (stationary initial state).
  void reset();

  /// Advances the turbulence by dt_s and returns the wind at time t_s (the start of the step
  /// that will use it). Call once per simulation step with increasing t_s.
  const Eigen::Vector3d& update(double t_s, double dt_s);

  const Eigen::Vector3d& wind() const { return wind_; }
  const WindParams& params() const { return params_; }

  /// Schedules one more gust (fault injection at run time); false if any field is not finite
  /// or the duration is not positive. Allocates: call from a command, not from a step.
  bool addGust(const Gust& gust);

  /// Gust profile sum at time t_s (no turbulence), for tests and plots.
  Eigen::Vector3d gustAt(double t_s) const;

private:
  WindParams params_;
  Rng rng_;
  Eigen::Vector3d turbulence_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d wind_{Eigen::Vector3d::Zero()};
  double cached_dt_s_{-1.0};
  double decay_{0.0};
  double drive_{0.0};
};

}  // namespace omnindt::sim
