// Servo health monitor: a healthy servo with realistic errors (a lag and backlash the model only
// approximates, encoder noise and quantisation, a feedback delay) never trips; a seized one is
// found within the bound's time once its command moves away; silent feedback is found; bad
// configurations are refused and failures latch. The same holds when the feedback's clock is not
// ours: a plant that falls behind (a real-time simulator under load) or a source clock ahead.
#include "allocation/ServoHealthMonitor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <random>

namespace omnindt::allocation {
namespace {

constexpr double kRate = 3.14;  // rad/s, the reference servo

std::array<ServoUnitModel, kMaxTiltUnits> referenceUnits() {
  std::array<ServoUnitModel, kMaxTiltUnits> u{};
  for (auto& m : u) m = ServoUnitModel{kRate, -2.0, 2.0};
  return u;
}

// A servo unlike the model in the ways a real one is: 25 ms lag (the model assumes 20), 4 mrad
// backlash, 1 mrad noise, 12-bit quantisation, 100 Hz feedback delivered 5 ms late. Stepped at 1 kHz.
class PlantServo {
 public:
  explicit PlantServo(unsigned seed) : rng_(seed) {}
  void step(double target, double dt) {
    if (stuck_) return;
    const double delta = std::clamp((target - drive_) * (1.0 - std::exp(-dt / 0.025)), -kRate * dt, kRate * dt);
    drive_ += delta;
    out_ = std::clamp(out_, drive_ - 0.002, drive_ + 0.002);
  }
  double measure() {
    const double q = 2.0 * M_PI / 4096.0;
    return q * std::round((out_ + 0.001 * noise_(rng_)) / q);
  }
  bool stuck_{false};
  double out_{0.0};

 private:
  double drive_{0.0};
  std::mt19937 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

// Runs the monitor against the plant for `seconds`: the command is a rate-limited random walk
// (as the allocator's output is), at 400 Hz; calls `at` each 1 ms step. The plant has its own
// clock (as the simulator's plant does): it steps 1 ms whenever plant_steps(k) says it runs in
// wall step k (always, by default), and its feedback is sampled and stamped in that clock.
struct Bench {
  ServoHealthMonitor monitor;
  std::array<PlantServo, 4> plant{PlantServo(1), PlantServo(2), PlantServo(3), PlantServo(4)};
  std::array<double, kMaxTiltUnits> command{};
  std::uint64_t now_us{1'000'000};
  std::uint64_t plant_us{1'000'000};
  std::function<bool(int)> plant_steps = [](int) { return true; };
  struct Sample {
    std::uint64_t sample_us;
    std::array<double, kMaxTiltUnits> angle;
  };
  std::deque<Sample> in_flight;
  std::mt19937 rng{7};
  double largest_error{0.0};
  bool feedback{true};
  int wall_step{0};

  Bench() { EXPECT_TRUE(monitor.configure(ServoMonitorConfig{}, 4, referenceUnits())); }

  template <typename At>
  void run(double seconds, double command_speed, At at) {
    std::uniform_real_distribution<double> pick(-1.2, 1.2);
    std::array<double, 4> goal{};
    const int steps = static_cast<int>(seconds * 1000.0);
    for (int k = 0; k < steps; ++k, ++wall_step) {
      now_us += 1000;
      at(k);
      if (k % 5 == 0) {  // the command moves towards a random goal (new one every 0.5 s), rate-limited
        for (int j = 0; j < 4; ++j) {
          if (k % 500 == 0) goal[j] = pick(rng);
          const double step = command_speed * 0.0025 * 2.0;  // two 400 Hz cycles' worth
          command[j] += std::clamp(goal[j] - command[j], -step, step);
        }
      }
      if (k % 2 == 0) monitor.command(now_us, command);  // 500 Hz allocator
      if (plant_steps(wall_step)) {
        plant_us += 1000;
        for (int j = 0; j < 4; ++j) plant[j].step(command[j], 1e-3);
        if (plant_us % 10'000 == 0 && feedback) {
          Sample s{plant_us, {}};
          s.angle.fill(NAN);
          for (int j = 0; j < 4; ++j) s.angle[j] = plant[j].measure();
          in_flight.push_back(s);
        }
        // Delivered 5 ms later in the plant's clock, stamped with it; received now in ours.
        while (!in_flight.empty() && in_flight.front().sample_us + 5000 <= plant_us) {
          monitor.measurement(now_us, plant_us, in_flight.front().sample_us, in_flight.front().angle);
          in_flight.pop_front();
        }
      }
      monitor.update(now_us);
      for (int j = 0; j < 4; ++j) {
        if (std::isfinite(monitor.error(j)) && !plant[j].stuck_) {
          largest_error = std::max(largest_error, std::fabs(monitor.error(j)));
        }
      }
    }
  }
};

// A plant that cannot keep up with the wall clock (a real-time simulator under load): it runs
// 4 of every 5 ms, and stalls for 60 ms every 2 s, so its clock falls behind ours by 0.23 s a
// second (2.3 s after 10 s).
bool slowPlantSteps(int wall_step) { return wall_step % 5 != 4 && wall_step % 2000 >= 60; }

TEST(ServoHealthMonitor, HealthyServosAtFullRateNeverTrip) {
  Bench b;
  b.run(60.0, kRate, [](int) {});
  std::printf("healthy servos, commands at the rate limit for 60 s: largest |measured - expected| %.4f rad "
              "(bound %.2f)\n", b.largest_error, ServoMonitorConfig{}.error_max_rad);
  EXPECT_EQ(b.monitor.failedMask(), 0u);
  EXPECT_LT(b.largest_error, 0.6 * ServoMonitorConfig{}.error_max_rad) << "margin (a 25 % lag mismatch slewing at the rate limit all the time)";
  for (int j = 0; j < 4; ++j) EXPECT_EQ(b.monitor.health(j), ServoHealth::kOk);
}

TEST(ServoHealthMonitor, StuckServoIsFoundOnceItsCommandMovesAway) {
  Bench b;
  std::uint64_t stuck_at = 0;
  b.run(3.0, kRate, [&](int k) {
    if (k == 1000) {
      b.plant[1].stuck_ = true;
      stuck_at = b.now_us;
    }
  });
  ASSERT_EQ(b.monitor.stuckMask(), 1u << 1);
  EXPECT_EQ(b.monitor.health(1), ServoHealth::kStuck);
  EXPECT_EQ(b.monitor.failedMask(), 1u << 1) << "only the seized one";
  const double after = 1e-6 * static_cast<double>(b.monitor.failedAtUs(1) - stuck_at);
  std::printf("stuck servo found %.3f s after it seized (commands at the rate limit)\n", after);
  // The command needs bound / rate to leave the bound, plus the lag, plus error_time_s.
  EXPECT_GT(after, ServoMonitorConfig{}.error_time_s);
  EXPECT_LT(after, ServoMonitorConfig{}.error_max_rad / kRate + 0.05 + ServoMonitorConfig{}.error_time_s + 0.6);
  // Held where it is measured.
  EXPECT_NEAR(b.monitor.measuredAngle(1), b.plant[1].out_, 0.005);
  // Latched: a command back at the stuck angle does not clear it.
  b.command[1] = b.plant[1].out_;
  b.run(0.5, 0.0, [](int) {});
  EXPECT_EQ(b.monitor.stuckMask(), 1u << 1);
}

TEST(ServoHealthMonitor, ServoStuckWhereItsCommandStaysIsNotAFailure) {
  // Nothing to see while the command does not move: the unit does what it is asked.
  Bench b;
  b.run(1.0, 0.0, [&](int k) {
    if (k == 10) b.plant[2].stuck_ = true;
  });
  EXPECT_EQ(b.monitor.failedMask(), 0u);
}

TEST(ServoHealthMonitor, SilentFeedbackIsFoundAfterItsTimeout) {
  Bench b;
  b.run(0.5, kRate, [](int) {});
  ASSERT_EQ(b.monitor.failedMask(), 0u);
  const std::uint64_t silent_from = b.now_us;
  b.feedback = false;
  b.run(0.5, kRate, [](int) {});
  EXPECT_EQ(b.monitor.silentMask(), 0xFu);
  EXPECT_EQ(b.monitor.stuckMask(), 0u);
  EXPECT_EQ(b.monitor.health(0), ServoHealth::kSilent);
  const double after = 1e-6 * static_cast<double>(b.monitor.failedAtUs(0) - silent_from);
  EXPECT_GT(after, ServoMonitorConfig{}.feedback_timeout_s - 0.011);
  EXPECT_LT(after, ServoMonitorConfig{}.feedback_timeout_s + 0.02);
}

TEST(ServoHealthMonitor, HealthyServosOnAPlantSlowerThanOurClockNeverTrip) {
  // The feedback's clock falls ever further behind ours (0.23 s a second): judged in its own
  // time base, a servo that follows is not a failure. Judged in ours (the sample time taken as
  // our time), the offset alone makes a slewing servo look 0.06 s ahead of its commands.
  Bench b;
  b.plant_steps = slowPlantSteps;
  b.run(30.0, kRate, [](int) {});
  std::printf("healthy servos, plant at 80 %% of our clock with 60 ms stalls, 30 s: feedback %.2f s behind, "
              "largest |measured - expected| %.4f rad\n", 1e-6 * static_cast<double>(b.now_us - b.plant_us), b.largest_error);
  EXPECT_GT(b.now_us - b.plant_us, 6'000'000u) << "the plant's clock is far behind (the bench works)";
  EXPECT_EQ(b.monitor.failedMask(), 0u);
  EXPECT_LT(b.largest_error, 0.6 * ServoMonitorConfig{}.error_max_rad);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(b.monitor.health(j), ServoHealth::kOk);
}

TEST(ServoHealthMonitor, StuckServoOnAPlantSlowerThanOurClockIsStillFound) {
  // Seized 5 s in, with the plant's clock 1.2 s behind ours (older than any history of
  // commands), and 30 ms before one of its stalls (the model restarts from the measured angles
  // there): found as on a plant in step with us.
  for (const int seized_at_ms : {5000, 5970}) {
    Bench b;
    b.plant_steps = slowPlantSteps;
    std::uint64_t stuck_at = 0;
    b.run(7.0, kRate, [&](int k) {
      if (k == seized_at_ms) {
        b.plant[1].stuck_ = true;
        stuck_at = b.plant_us;  // in the plant's clock, as failedAtUs
      }
    });
    ASSERT_EQ(b.monitor.stuckMask(), 1u << 1) << seized_at_ms;
    EXPECT_EQ(b.monitor.failedMask(), 1u << 1) << "only the seized one";
    const double after = 1e-6 * static_cast<double>(b.monitor.failedAtUs(1) - stuck_at);
    std::printf("stuck servo on the slow plant (seized at %d ms) found %.3f s (plant time) after it seized\n",
                seized_at_ms, after);
    EXPECT_GT(after, ServoMonitorConfig{}.error_time_s);
    EXPECT_LT(after, ServoMonitorConfig{}.error_max_rad / kRate + 0.05 + ServoMonitorConfig{}.error_time_s + 0.6);
  }
}

TEST(ServoHealthMonitor, FeedbackClockAheadOfOursIsJudgedInItsOwnTime) {
  // A source whose clock is 3 s ahead of ours (its own oscillator, never synchronised), with a
  // plant in step with us: still no trip, and a seized servo still found.
  Bench b;
  b.plant_us += 3'000'000;
  b.run(10.0, kRate, [&](int k) {
    if (k == 8000) b.plant[3].stuck_ = true;
  });
  EXPECT_EQ(b.monitor.failedMask(), 1u << 3);
  EXPECT_LT(b.largest_error, 0.6 * ServoMonitorConfig{}.error_max_rad);
}

TEST(ServoHealthMonitor, SilenceIsNotJudgedOverAGapInOurOwnCalls) {
  // dds_e2e (real time, loaded machine): the allocator did not run for 128 ms, nor did the
  // simulator publish meanwhile; on its return all four units were declared silent. We were not
  // watching: the source gets a full timeout from our return; one that stays silent is still found.
  std::array<double, kMaxTiltUnits> cmd{}, meas{};
  meas.fill(NAN);
  for (int j = 0; j < 4; ++j) meas[j] = 0.0;
  std::uint64_t t = 1'000'000;
  auto cycle = [&](ServoHealthMonitor& m, bool feedback) {
    m.command(t, cmd);
    if (feedback) m.measurement(t, t, t, meas);
    m.update(t);
    t += 10'000;
  };
  ServoHealthMonitor back;
  ASSERT_TRUE(back.configure(ServoMonitorConfig{}, 4, referenceUnits()));
  for (int k = 0; k < 20; ++k) cycle(back, true);
  t += 120'000;  // nothing runs for 0.13 s: no command, no sample, no update
  cycle(back, false);
  EXPECT_EQ(back.silentMask(), 0u) << "a gap of ours is not the source's silence";
  for (int k = 0; k < 5; ++k) cycle(back, true);  // the source is back within its timeout
  EXPECT_EQ(back.silentMask(), 0u);
  for (int k = 0; k < 12; ++k) cycle(back, false);  // a real silence while we keep running
  EXPECT_EQ(back.silentMask(), 0xFu);

  ServoHealthMonitor dead;  // silent across a gap of ours, and after it
  ASSERT_TRUE(dead.configure(ServoMonitorConfig{}, 4, referenceUnits()));
  for (int k = 0; k < 20; ++k) cycle(dead, true);
  t += 120'000;
  for (int k = 0; k < 12; ++k) cycle(dead, false);
  EXPECT_EQ(dead.silentMask(), 0xFu) << "still silent 0.11 s after our return";
}

TEST(ServoHealthMonitor, OneUnitReportingNaNIsSilentAndNeverHeardIsUnmonitored) {
  ServoHealthMonitor m;
  ASSERT_TRUE(m.configure(ServoMonitorConfig{}, 4, referenceUnits()));
  std::array<double, kMaxTiltUnits> cmd{}, meas{};
  meas.fill(NAN);
  meas[0] = meas[1] = 0.0;
  std::uint64_t t = 1'000'000;
  for (int k = 0; k < 20; ++k, t += 10'000) {
    m.command(t, cmd);
    if (k >= 10) meas[1] = NAN;  // unit 1's encoder stops reporting
    m.measurement(t, t, t, meas);
    m.update(t);
  }
  EXPECT_EQ(m.health(0), ServoHealth::kOk);
  EXPECT_EQ(m.health(1), ServoHealth::kOk) << "0.09 s: within the timeout";
  for (int k = 0; k < 5; ++k, t += 10'000) {
    m.command(t, cmd);
    m.measurement(t, t, t, meas);
    m.update(t);
  }
  EXPECT_EQ(m.health(1), ServoHealth::kSilent);
  EXPECT_EQ(m.health(2), ServoHealth::kUnmonitored);
  EXPECT_EQ(m.failedMask(), 1u << 1);
  EXPECT_TRUE(std::isnan(m.error(2)));
  EXPECT_TRUE(std::isnan(m.measuredAngle(3)));
}

TEST(ServoHealthMonitor, BadConfigurationIsRefusedAndFailuresSurviveAReconfiguration) {
  ServoHealthMonitor m;
  ServoMonitorConfig bad;
  bad.error_max_rad = 0.0;
  EXPECT_FALSE(m.configure(bad, 4, referenceUnits()));
  bad = {};
  bad.feedback_timeout_s = NAN;
  EXPECT_FALSE(m.configure(bad, 4, referenceUnits()));
  bad = {};
  bad.time_constant_s = -1.0;
  EXPECT_FALSE(m.configure(bad, 4, referenceUnits()));
  EXPECT_FALSE(m.configure(ServoMonitorConfig{}, kMaxTiltUnits + 1, referenceUnits()));
  auto units = referenceUnits();
  units[0].rate_limit_rad_s = 0.0;
  EXPECT_FALSE(m.configure(ServoMonitorConfig{}, 4, units));

  ASSERT_TRUE(m.configure(ServoMonitorConfig{}, 4, referenceUnits()));
  std::array<double, kMaxTiltUnits> cmd{}, meas{};
  std::uint64_t t = 1'000'000;
  for (int k = 0; k < 100; ++k, t += 2'500) {
    cmd[0] = std::min(1.0, cmd[0] + kRate * 0.0025);  // commanded away, measured at 0
    m.command(t, cmd);
    m.measurement(t, t, t, meas);
    m.update(t);
  }
  ASSERT_EQ(m.stuckMask(), 1u);
  ServoMonitorConfig wider;
  wider.error_max_rad = 1.5;
  ASSERT_TRUE(m.configure(wider, 4, referenceUnits()));
  EXPECT_EQ(m.stuckMask(), 1u) << "a parameter change does not forgive it";
  m.clearFailures();
  EXPECT_EQ(m.failedMask(), 0u);
}

}  // namespace
}  // namespace omnindt::allocation
