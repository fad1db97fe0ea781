// Servo feedback: rate, delay (timestamp_sample), quantisation, noise, silence, bad parameters.
#include "simulation/ServoFeedback.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace omnindt::sim {
namespace {

// Steps at 1 kHz for `seconds` with the true angles `truth(t)`; returns the delivered samples.
template <typename Truth>
std::vector<ServoFeedbackSample> run(ServoFeedbackModel& m, double seconds, Truth truth, std::uint64_t& t_us) {
  std::vector<ServoFeedbackSample> out;
  for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) {
    t_us += 1000;
    ServoFeedbackSample s;
    if (m.update(t_us, truth(t_us), s)) out.push_back(s);
  }
  return out;
}

TEST(ServoFeedback, RateDelayAndQuantisation) {
  ServoFeedbackParams p;
  p.noise_sigma_rad = 0.0;
  ServoFeedbackModel m(p);
  std::uint64_t t = 0;
  const auto ramp = [](std::uint64_t t_us) {
    std::array<double, kTiltUnitCount> a{};
    for (int j = 0; j < kTiltUnitCount; ++j) a[j] = 1e-6 * static_cast<double>(t_us) * (j + 1) * 0.1;
    return a;
  };
  const auto samples = run(m, 2.0, ramp, t);
  EXPECT_NEAR(static_cast<double>(samples.size()), 200.0, 2.0) << "100 Hz";
  for (const auto& s : samples) {
    EXPECT_EQ(s.timestamp_us - s.timestamp_sample_us, 5000u) << "5 ms late";
    const auto truth = ramp(s.timestamp_sample_us);
    for (int j = 0; j < kTiltUnitCount; ++j) {
      EXPECT_LE(std::fabs(s.angle_rad[j] - truth[j]), 0.5 * p.quantisation_rad + 1e-12);
      const double steps = s.angle_rad[j] / p.quantisation_rad;
      EXPECT_NEAR(steps, std::round(steps), 1e-9) << "on the encoder's grid";
    }
  }
}

TEST(ServoFeedback, NoiseHasItsSigmaAndSilenceDeliversNothing) {
  ServoFeedbackParams p;
  p.quantisation_rad = 0.0;
  p.noise_sigma_rad = 0.002;
  ServoFeedbackModel m(p);
  std::uint64_t t = 0;
  const auto still = [](std::uint64_t) { return std::array<double, kTiltUnitCount>{0.3, 0.3, 0.3, 0.3}; };
  const auto samples = run(m, 20.0, still, t);
  double sum2 = 0.0;
  int n = 0;
  for (const auto& s : samples) {
    for (double a : s.angle_rad) {
      sum2 += (a - 0.3) * (a - 0.3);
      ++n;
    }
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.002, 0.0002);
  m.setSilent(true);
  run(m, 0.01, still, t);  // what was in flight before the silence still arrives
  EXPECT_TRUE(run(m, 1.0, still, t).empty());
  m.setSilent(false);
  EXPECT_NEAR(static_cast<double>(run(m, 1.0, still, t).size()), 100.0, 2.0);
}

TEST(ServoFeedback, BadParametersFallBackToTheDefaults) {
  ServoFeedbackParams p;
  p.rate_hz = NAN;
  p.latency_s = -1.0;
  p.noise_sigma_rad = INFINITY;
  p.quantisation_rad = -0.1;
  ServoFeedbackModel m(p);
  const ServoFeedbackParams d;
  EXPECT_EQ(m.params().rate_hz, d.rate_hz);
  EXPECT_EQ(m.params().latency_s, d.latency_s);
  EXPECT_EQ(m.params().noise_sigma_rad, d.noise_sigma_rad);
  EXPECT_EQ(m.params().quantisation_rad, d.quantisation_rad);
}

}  // namespace
}  // namespace omnindt::sim
