#include "simulation/Wind.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace omnindt::sim {

WindModel::WindModel(const WindParams& params) : params_(params), rng_(params.seed) { reset(); }

void WindModel::reset() {
  rng_.seed(params_.seed);
  // Start from the stationary distribution so the statistics do not depend on the start time.
  for (int i = 0; i < 3; ++i) {
    turbulence_[i] = params_.turbulence_sigma_m_s[i] * rng_.normal();
  }
  wind_ = params_.mean_m_s + turbulence_;
  cached_dt_s_ = -1.0;
}

bool WindModel::addGust(const Gust& gust) {
  if (!std::isfinite(gust.start_s) || !std::isfinite(gust.ramp_s) || !(gust.duration_s > 0.0) ||
      !std::isfinite(gust.duration_s) || !gust.velocity_m_s.allFinite()) {
    return false;
  }
  params_.gusts.push_back(gust);
  return true;
}

Eigen::Vector3d WindModel::gustAt(double t_s) const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Gust& g : params_.gusts) {
    const double tau = t_s - g.start_s;
    if (!(tau > 0.0) || !(tau < g.duration_s)) {
      continue;  // also skips NaN schedules
    }
    const double ramp = std::clamp(g.ramp_s, 0.0, 0.5 * g.duration_s);
    double shape = 1.0;
    if (ramp > 0.0) {
      const double edge = std::min(tau, g.duration_s - tau);
      if (edge < ramp) {
        shape = 0.5 * (1.0 - std::cos(std::numbers::pi * edge / ramp));
      }
    }
    sum += shape * g.velocity_m_s;
  }
  return sum;
}

const Eigen::Vector3d& WindModel::update(double t_s, double dt_s) {
  if (dt_s != cached_dt_s_) {
    const double tc = std::max(params_.turbulence_correlation_s, 1e-6);
    decay_ = std::exp(-dt_s / tc);
    drive_ = std::sqrt(std::max(0.0, 1.0 - decay_ * decay_));
    cached_dt_s_ = dt_s;
  }
  wind_ = params_.mean_m_s + turbulence_ + gustAt(t_s);
  for (int i = 0; i < 3; ++i) {
    turbulence_[i] = decay_ * turbulence_[i] + params_.turbulence_sigma_m_s[i] * drive_ * rng_.normal();
  }
  return wind_;
}

}  // namespace omnindt::sim
