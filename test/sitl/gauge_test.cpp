// The thickness gauge chain in SITL, lockstep: gauge_sim writes Cygnus bytes into a real
// pseudo-terminal, the echometer driver reads it, and a stand-in for arm_sim publishes the contact
// truth (sim_arm_body_load) at 1 kHz. Coupled: 19.00 mm at 4 Hz with three echoes; no gel, force
// out of the band, misaligned: no-readings; garbage and silence: errors, no valid sample, nothing
// stops; a new plate thickness comes out scaled by the velocity; the pump runs its dose; a gauge
// that goes away is reopened; and two runs with one seed give the same samples.
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "SitlHarness.hpp"
#include "echometer/Echometer.hpp"
#include "gauge_sim/GaugeSimModule.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/couplant_pump.hpp"
#include "uorb/topics/sim_arm_body_load.hpp"
#include "uorb/topics/thickness_sample.hpp"

using namespace omnindt;
namespace fs = std::filesystem;

namespace {

constexpr double kSteelAt6400 = 19.0 * 6400.0 / 5920.0;  // what the gauge shows for 19 mm of steel
// The gauge rounds 20.5405 mm to 20.55 (0.05 mm steps); scaled back that is 19.00875 mm.
constexpr double kReported = 20.55 * 5920.0 / 6400.0;

// Publishes the probe's contact truth as arm_sim would, at 1 kHz on the simulator's queue: the
// wall ahead (outward normal -x), the probe tilted by `misalignment` degrees about z.
class ContactStandIn final : public platform::ScheduledWorkItem {
 public:
  ContactStandIn() : WorkItem("contact_stand_in", platform::wq_configurations::sim) { ScheduleOnInterval(1000); }
  ~ContactStandIn() override { Deinit(); }
  void press(double force, double misalignment_deg = 0.0) {
    in_contact_ = true;
    force_ = force;
    misalignment_ = misalignment_deg;
  }
  void release() {
    in_contact_ = false;
    force_ = 0.0;
  }

 private:
  void Run() override {
    sim_arm_body_load_s l{};
    l.timestamp = hrt_absolute_time();
    l.in_contact = in_contact_;
    l.surface_enabled = true;
    l.contact_normal_force = static_cast<float>(force_);
    const double a = misalignment_ * M_PI / 180.0;
    l.probe_axis[0] = static_cast<float>(std::cos(a));
    l.probe_axis[1] = static_cast<float>(std::sin(a));
    l.surface_normal[0] = -1.0f;
    pub_.publish(l);
  }
  bool in_contact_{false};
  double force_{0.0}, misalignment_{0.0};
  uORB::Publication<sim_arm_body_load_s> pub_{ORB_ID(sim_arm_body_load)};
};

class GaugeScenario {
 public:
  explicit GaugeScenario(const std::string &setup = "") {
    char tmpl[] = "/tmp/omnindt-gauge-XXXXXX";
    EXPECT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    device_ = (dir_ / "gauge_pty").string();
    // The image's own gauge, driver and arm plant make way for the test's gauge on its own pty and
    // the contact stand-in (the only publisher of sim_arm_body_load here).
    sitl.run("arm_sim stop; echometer stop; gauge_sim stop");
    sitl.run(setup + "gauge_sim start -l " + device_ + "; echometer start -d " + device_);
  }
  ~GaugeScenario() { fs::remove_all(dir_); }

  // Advances in 10 ms steps, collecting every sample (none is lost: at most one per driver poll).
  std::vector<thickness_sample_s> run(double seconds) {
    std::vector<thickness_sample_s> got;
    const int steps = static_cast<int>(std::lround(seconds / 0.01));
    for (int i = 0; i < steps; ++i) {
      sitl.advance(0.01);
      thickness_sample_s s;
      while (sub_.update(&s)) got.push_back(s);
    }
    EXPECT_EQ(sub_.lost(), 0u);
    return got;
  }
  void prime(uint32_t id, double seconds = 1.0) {
    couplant_pump_s c{};
    c.timestamp = hrt_absolute_time();
    c.command_id = id;
    c.run = true;
    c.duration = static_cast<float>(seconds);
    pump_pub_.publish(c);
    run(seconds + 0.1);
  }
  Echometer &driver() { return *dynamic_cast<Echometer *>(sitl.modules().get("echometer")); }
  GaugeSimModule &gauge() { return *dynamic_cast<GaugeSimModule *>(sitl.modules().get("gauge_sim")); }

  test::SitlHarness sitl;
  ContactStandIn contact;
  std::string device_;

 private:
  fs::path dir_;
  uORB::Subscription sub_{ORB_ID(thickness_sample)};
  uORB::Publication<couplant_pump_s> pump_pub_{ORB_ID(couplant_pump)};
};

int count_valid(const std::vector<thickness_sample_s> &v) {
  int n = 0;
  for (const auto &s : v) n += s.valid ? 1 : 0;
  return n;
}

TEST(GaugeSitl, ACoupledProbeReads19mmAtFourHzWithThreeEchoes) {
  GaugeScenario g;
  g.prime(1);
  g.contact.press(3.5);
  g.run(0.5);
  const auto samples = g.run(10.0);
  ASSERT_GE(samples.size(), 39u);
  ASSERT_LE(samples.size(), 41u);
  for (size_t i = 0; i < samples.size(); ++i) {
    const thickness_sample_s &s = samples[i];
    ASSERT_TRUE(s.valid) << i;
    EXPECT_NEAR(s.thickness, 19.0, 0.05) << i;
    EXPECT_NEAR(s.thickness, kReported, 0.05 * 5920.0 / 6400.0 + 1e-4) << i;  // at most one step of noise
    EXPECT_EQ(s.echo_count, 3);
    EXPECT_FLOAT_EQ(s.velocity, 5920.0f);
    EXPECT_FLOAT_EQ(s.resolution, 0.05f);
    EXPECT_EQ(s.error_count, 0u);
    if (i > 0) {
      EXPECT_EQ(s.timestamp_sample - samples[i - 1].timestamp_sample, 250000u) << "packets at 4 Hz";
    }
  }
  EXPECT_NEAR(samples.back().thickness_raw, kSteelAt6400, 0.05);
  EXPECT_EQ(g.gauge().lateWrites(), 0u);
}

TEST(GaugeSitl, AnUncoupledProbeGivesNoReadings) {
  GaugeScenario g;
  auto expect_no_readings = [&](const char *what) {
    const auto samples = g.run(3.0);
    EXPECT_GE(samples.size(), 11u) << what;  // the gauge keeps talking: no-reading packets
    for (const auto &s : samples) {
      EXPECT_FALSE(s.valid) << what;
      EXPECT_TRUE(std::isnan(s.thickness)) << what;
      EXPECT_EQ(s.echo_count, 0) << what;
      EXPECT_EQ(s.raw_status & 1, 1) << what;
    }
  };
  g.contact.press(3.5);
  expect_no_readings("pressed without gel");
  g.contact.release();
  g.prime(1);
  expect_no_readings("gel, free air");
  g.contact.press(1.5);
  expect_no_readings("force below the band");
  g.contact.press(7.0);
  expect_no_readings("force above the band");
  g.contact.press(3.5, 6.0);
  expect_no_readings("6 degrees off the normal");
  g.contact.press(3.5, 1.0);
  g.run(0.3);
  EXPECT_GE(count_valid(g.run(2.0)), 7) << "the same probe, aligned and in the band";
}

TEST(GaugeSitl, TheGelLastsThreeContacts) {
  GaugeScenario g;
  g.prime(1);
  for (int contact = 0; contact < 3; ++contact) {
    g.contact.press(3.5);
    g.run(0.3);
    EXPECT_GE(count_valid(g.run(1.0)), 3) << "contact " << contact;
    g.contact.release();
    g.run(0.5);
  }
  g.contact.press(3.5);
  g.run(0.3);
  EXPECT_EQ(count_valid(g.run(2.0)), 0) << "dry after three contacts";
  g.contact.release();
  g.prime(2);
  g.contact.press(3.5);
  g.run(0.3);
  EXPECT_GE(count_valid(g.run(1.0)), 3) << "primed again";
}

TEST(GaugeSitl, GarbageAndSilenceCountErrorsAndNeverGiveAValidSample) {
  GaugeScenario g;
  g.prime(1);
  g.contact.press(3.5);
  g.run(0.5);
  ASSERT_GE(count_valid(g.run(1.0)), 3);
  g.sitl.run("gauge_sim garbage");
  const uint64_t errors_before = g.driver().counters().errors();
  const auto garbage = g.run(10.0);
  EXPECT_EQ(count_valid(garbage), 0);
  const uint64_t garbage_errors = g.driver().counters().errors() - errors_before;
  EXPECT_GT(garbage_errors, 100u);
  g.sitl.run("gauge_sim silent");
  const uint64_t errors_silent = g.driver().counters().errors();
  EXPECT_TRUE(g.run(5.0).empty());
  EXPECT_EQ(g.driver().counters().errors(), errors_silent);
  EXPECT_TRUE(g.driver().isOpen());
  g.sitl.run("gauge_sim ok");
  const auto back = g.run(2.0);
  ASSERT_GE(count_valid(back), 7);
  EXPECT_GE(back.back().error_count, garbage_errors);
  g.sitl.run("echometer status; gauge_sim status");
  EXPECT_NE(g.sitl.output().find("line ok"), std::string::npos);
}

TEST(GaugeSitl, ANewPlateThicknessComesOutScaledByTheVelocity) {
  GaugeScenario g;
  g.prime(1);
  g.contact.press(3.5);
  g.run(0.5);
  g.sitl.run("gauge_sim thickness 12.5");
  g.run(0.3);
  auto samples = g.run(2.0);
  ASSERT_GE(count_valid(samples), 7);
  for (const auto &s : samples) EXPECT_NEAR(s.thickness, 12.5, 0.05);
  // The driver told the wrong material: it scales by what it was told (6400 -> the raw value).
  g.sitl.run("param set ECHO_VEL 6400");
  g.run(0.3);
  samples = g.run(2.0);
  ASSERT_GE(count_valid(samples), 7);
  for (const auto &s : samples) EXPECT_NEAR(s.thickness, 12.5 * 6400.0 / 5920.0, 0.05);
  // Aluminium plate, driver told aluminium: the true thickness again.
  g.sitl.run("param set ECHO_VEL 6320; param set GSIM_VEL 6320");
  g.run(0.3);
  samples = g.run(2.0);
  ASSERT_GE(count_valid(samples), 7);
  for (const auto &s : samples) {
    EXPECT_NEAR(s.thickness, 12.5, 0.05);
    EXPECT_FLOAT_EQ(s.velocity, 6320.0f);
  }
  g.sitl.run("param set GSIM_INCH 1");
  g.run(0.3);
  samples = g.run(1.0);
  ASSERT_FALSE(samples.empty());
  EXPECT_EQ(count_valid(samples), 0) << "inch readings are not valid millimetres";
  EXPECT_NEAR(samples.back().thickness_raw, 12.5 * 6400.0 / 6320.0, 0.06);
}

TEST(GaugeSitl, ThePumpRunsItsDoseAndReportsIt) {
  GaugeScenario g;
  uORB::Subscription status_sub{ORB_ID(couplant_pump_status)};
  uORB::Publication<couplant_pump_s> cmd_pub{ORB_ID(couplant_pump)};
  couplant_pump_s cmd{};
  cmd.command_id = 7;
  cmd.run = true;
  cmd.duration = 2.0f;
  cmd_pub.publish(cmd);
  g.run(1.0);
  couplant_pump_s st{};
  ASSERT_TRUE(status_sub.copy(&st));
  EXPECT_EQ(st.command_id, 7u);
  EXPECT_TRUE(st.run);
  g.run(1.5);
  ASSERT_TRUE(status_sub.copy(&st));
  EXPECT_FALSE(st.run);
  EXPECT_NEAR(st.duration, 2.0, 1e-6);
  EXPECT_NEAR(st.gel_remaining, 19.0, 1e-4);
  EXPECT_EQ(st.doses, 2);
  EXPECT_FALSE(st.empty);
  cmd.command_id = 8;
  cmd.duration = 0.0f;  // refused: acknowledged, not running
  cmd_pub.publish(cmd);
  g.run(0.1);
  ASSERT_TRUE(status_sub.copy(&st));
  EXPECT_EQ(st.command_id, 8u);
  EXPECT_FALSE(st.run);
  EXPECT_NEAR(st.gel_remaining, 19.0, 1e-4);
}

TEST(GaugeSitl, AGaugeThatGoesAwayIsReopened) {
  GaugeScenario g;
  g.prime(1);
  g.contact.press(3.5);
  g.run(0.5);
  ASSERT_GE(count_valid(g.run(1.0)), 3);
  g.sitl.run("gauge_sim stop");
  EXPECT_TRUE(g.run(2.0).empty());
  EXPECT_FALSE(g.driver().isOpen());
  EXPECT_EQ(g.driver().deviceErrors(), 2u) << "the hang-up, then one failed reopen a second later";
  g.sitl.run("echometer status");
  EXPECT_NE(g.sitl.output().find("No such file"), std::string::npos) << g.sitl.output();
  g.sitl.run("gauge_sim start -l " + g.device_);
  g.prime(2);  // a new gauge_sim: a new, dry probe
  g.run(0.5);
  EXPECT_TRUE(g.driver().isOpen());
  EXPECT_GE(count_valid(g.run(2.0)), 7);
}

// Each gauge_sim parameter, set, changes what comes out of the driver.
struct Pressed {
  std::vector<thickness_sample_s> samples;
  int valid;
};
Pressed press_and_read(const std::string &setup, double force = 3.5, double misalignment = 0.0, double seconds = 2.0) {
  GaugeScenario g(setup);
  g.prime(1);
  g.contact.press(force, misalignment);
  g.run(0.3);
  Pressed p;
  p.samples = g.run(seconds);
  p.valid = count_valid(p.samples);
  return p;
}

TEST(GaugeSitl, EveryGaugeParameterHasItsEffect) {
  const Pressed reference = press_and_read("param set GSIM_NOISE 0; ");
  ASSERT_GE(reference.valid, 7);
  EXPECT_FLOAT_EQ(reference.samples.back().thickness_raw, 20.55f);

  const Pressed low_res = press_and_read("param set GSIM_NOISE 0; param set GSIM_HIRES 0; ");
  ASSERT_GE(low_res.valid, 7);
  EXPECT_FLOAT_EQ(low_res.samples.back().resolution, 0.1f);
  EXPECT_FLOAT_EQ(low_res.samples.back().thickness_raw, 20.5f);

  const Pressed one_echo = press_and_read("param set GSIM_ECHOES 1; ");
  ASSERT_GE(one_echo.valid, 7);
  EXPECT_EQ(one_echo.samples.back().echo_count, 1);

  const Pressed fast = press_and_read("param set GSIM_RATE_HZ 10; ");
  ASSERT_GE(fast.samples.size(), 19u);
  EXPECT_EQ(fast.samples[5].timestamp_sample - fast.samples[4].timestamp_sample, 100000u);

  EXPECT_EQ(press_and_read("param set GSIM_F_MIN 4; ").valid, 0) << "3.5 N below a raised band";
  EXPECT_EQ(press_and_read("param set GSIM_F_MIN 1; param set GSIM_F_MAX 3; ").valid, 0) << "3.5 N above a lowered band";
  EXPECT_GE(press_and_read("param set GSIM_F_MIN 1; param set GSIM_F_MAX 3; ", 2.0).valid, 7);
  EXPECT_EQ(press_and_read("param set GSIM_ALIGN_DEG 0.5; ", 3.5, 1.0).valid, 0) << "1 degree off, 0.5 allowed";
  EXPECT_GE(press_and_read("param set GSIM_ALIGN_DEG 10; ", 3.5, 8.0).valid, 7) << "8 degrees off, 10 allowed";
  EXPECT_EQ(press_and_read("param set GSIM_PUMP_MLS 0.25; ").valid, 0) << "1 s of a slow pump: half a dose";
  EXPECT_EQ(press_and_read("param set GSIM_DOSE_ML 1; ").valid, 0) << "1 s of pumping: half a larger dose";
  EXPECT_EQ(press_and_read("param set GSIM_GEL_ML 0.2; ").valid, 0) << "0.2 ml in the reservoir: no dose";
  EXPECT_EQ(press_and_read("param set GSIM_PUMP_TMAX 0.5; ").valid, 0) << "a 1 s run refused";

  const Pressed quiet = press_and_read("param set GSIM_NOISE 0; ", 3.5, 0.0, 5.0);
  const Pressed noisy = press_and_read("param set GSIM_NOISE 0.3; ", 3.5, 0.0, 5.0);
  auto spread = [](const Pressed &p) {
    float lo = 1e9f, hi = -1e9f;
    for (const auto &s : p.samples) {
      if (!s.valid) continue;
      lo = std::min(lo, s.thickness);
      hi = std::max(hi, s.thickness);
    }
    return hi - lo;
  };
  EXPECT_EQ(spread(quiet), 0.0f);
  EXPECT_GT(spread(noisy), 0.3f);
}

TEST(GaugeSitl, GelUsesParameterSetsHowManyContactsADoseLasts) {
  GaugeScenario g("param set GSIM_GEL_USES 1; ");
  g.prime(1);
  g.contact.press(3.5);
  g.run(0.3);
  EXPECT_GE(count_valid(g.run(1.0)), 3);
  g.contact.release();
  g.run(0.5);
  g.contact.press(3.5);
  g.run(0.3);
  EXPECT_EQ(count_valid(g.run(1.0)), 0) << "dry after one contact";
}

TEST(GaugeSitl, RetryParameterSetsHowSoonTheDriverReopens) {
  GaugeScenario g("param set ECHO_RETRY_MS 200; ");
  g.sitl.run("gauge_sim stop");
  g.run(0.05);
  ASSERT_FALSE(g.driver().isOpen());
  g.sitl.run("gauge_sim start -l " + g.device_);
  g.run(0.25);
  EXPECT_TRUE(g.driver().isOpen()) << "reopened within 200 ms, not the default 1 s";
}

// Samples of a seeded run with noise, contact changes and a garbage burst.
std::vector<thickness_sample_s> seeded_run(int seed) {
  GaugeScenario g("param set GSIM_SEED " + std::to_string(seed) + "; param set GSIM_NOISE 0.05; ");
  g.prime(1);
  g.contact.press(3.5);
  auto all = g.run(5.0);
  g.sitl.run("gauge_sim garbage");
  auto more = g.run(3.0);
  all.insert(all.end(), more.begin(), more.end());
  g.sitl.run("gauge_sim ok");
  g.contact.press(3.5, 2.0);
  more = g.run(5.0);
  all.insert(all.end(), more.begin(), more.end());
  EXPECT_EQ(g.gauge().lateWrites(), 0u);
  return all;
}

bool same_samples(const std::vector<thickness_sample_s> &a, const std::vector<thickness_sample_s> &b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(thickness_sample_s)) != 0) return false;
  }
  return true;
}

TEST(GaugeSitl, TheSameSeedGivesTheSameSamples) {
  const auto a = seeded_run(5), b = seeded_run(5), c = seeded_run(6);
  ASSERT_GT(a.size(), 30u);
  ASSERT_GT(count_valid(a), 20);
  EXPECT_TRUE(same_samples(a, b)) << a.size() << " vs " << b.size() << " samples";
  EXPECT_FALSE(same_samples(a, c)) << "another seed must change the noise (else this test proves nothing)";
}

}  // namespace
