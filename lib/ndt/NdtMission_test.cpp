// NdtMission against a small fake world (arm, F/T with its tare handshake, pump, gauge, vehicle,
// RC) that reacts to the mission's outputs each 20 ms step. Every test checks the invariants of
// every step's output (finite, force within [0, F_D], no thickness in a failed record).
#include "ndt/NdtMission.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <functional>
#include <random>
#include <vector>

using namespace omnindt::ndt;
using omnindt::inspection::MeasurementRecord;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr double kDt = 0.02;
constexpr double kFd = 3.5;

struct World {
  uint64_t now{1'000'000};
  // Arm (arm base frame): the tip at home, a wall ahead along x.
  Eigen::Vector3d home_tip{0.35, 0.0, 0.10};
  Eigen::Vector3d tip{home_tip};
  Eigen::Quaterniond tip_q{Eigen::Quaterniond::Identity()};
  ArmMode arm_mode{ArmMode::Idle};
  ArmMode commanded{ArmMode::Idle};
  Eigen::Vector3d setpoint_position{Eigen::Vector3d::Zero()};
  double commanded_force{0.0};
  double lambda{0.0};
  bool contact{false}, contact_lost{false}, arm_aborted{false};
  double wall_x{0.40};     // tip x of the wall; NaN: no wall
  double force_cap{1e9};   // the contact force never exceeds this (a soft or slipping surface)
  bool arm_alive{true};    // publishes arm_status
  bool arm_follows{true};  // executes the commanded mode
  bool arm_holds_always{false};
  // F/T
  bool ft_alive{true}, ft_stale{false}, ft_saturated{false}, ft_not_finite{false};
  bool tared{false};
  TareState tare_state{TareState::Idle};
  uint32_t tare_id{0};
  uint32_t pending_tare{0};
  int tare_steps{-1};
  std::vector<TareState> tare_outcomes;  // per request; empty: Done
  size_t tare_requests{0};
  Eigen::Vector3d lateral{Eigen::Vector3d::Zero()};  // extra F/T force (misalignment)
  // Pump
  bool pump_alive{true}, pump_empty{false};
  uint32_t pump_id{0};
  bool pump_running{false};
  double pump_left{0.0}, pump_ran{0.0};
  uint64_t pump_received{0};
  int pump_runs{0};
  // Gauge
  bool gauge_alive{true}, gauge_reads{true};
  double thickness{19.0};
  double gauge_noise{0.02};
  double gauge_clock{0.0};
  int gauge_count{0};
  bool gauge_fresh{false};
  bool gauge_valid{false};
  double gauge_value{0.0};
  // Vehicle
  bool flying{true}, rc_lost{false}, vision_lost{false}, status_alive{true}, pose_alive{true};
  Eigen::Vector3d position{0.0, 0.0, -1.5};
  Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};
  double battery{0.8};
  int battery_warning{0};
  bool battery_alive{true};
  // RC
  bool rc_alive{true};
  double ndt_switch{-1.0};

  Input input() const {
    Input in;
    in.now_us = now;
    if (arm_alive) {
      in.arm.received_us = now;
      in.arm.mode = arm_mode;
      in.arm.tip_position_m = tip;
      in.arm.tip_orientation = tip_q;
      in.arm.contact_force_n = lambda;
      in.arm.contact = contact;
      in.arm.contact_lost = contact_lost;
      in.arm.aborted = arm_aborted;
      const bool holding = arm_holds_always || (!tared && arm_mode != ArmMode::Idle);
      in.arm.hold = holding;
      in.arm.hold_reason = arm_holds_always ? ArmHoldReason::Other : holding ? ArmHoldReason::FtInvalid : ArmHoldReason::None;
    }
    if (ft_alive) {
      in.ft.received_us = now;
      in.ft.stale = ft_stale;
      in.ft.saturated = ft_saturated;
      in.ft.not_finite = ft_not_finite;
      in.ft.tared = tared;
      in.ft.tare_state = tare_state;
      in.ft.tare_command_id = tare_id;
      in.ft.force = Eigen::Vector3d(-lambda, 0.0, 0.0) + lateral;
      if (ft_not_finite) in.ft.force.setConstant(kNaN);
    }
    in.gauge.fresh = gauge_fresh;
    in.gauge.timestamp_us = now;
    in.gauge.valid = gauge_valid;
    in.gauge.thickness = gauge_value;
    in.gauge.echo_count = 3;
    in.gauge.velocity = 5920.0;
    if (pump_alive && pump_received != 0) {
      in.pump.received_us = pump_received;
      in.pump.command_id = pump_id;
      in.pump.running = pump_running;
      in.pump.ran_for_s = pump_ran;
      in.pump.empty = pump_empty;
    }
    if (status_alive) {
      in.vehicle.status_received_us = now;
      in.vehicle.armed = flying;
      in.vehicle.landed = !flying;
      in.vehicle.position_mode = flying;
      in.vehicle.rc_lost = rc_lost;
      in.vehicle.vision_lost = vision_lost;
    }
    if (pose_alive) {
      in.vehicle.pose_received_us = now;
      in.vehicle.position = position;
      in.vehicle.velocity = velocity;
    }
    if (battery_alive) {
      in.vehicle.battery_received_us = now;
      in.vehicle.battery_remaining = battery;
      in.vehicle.battery_warning = battery_warning;
    }
    if (rc_alive) {
      in.rc.received_us = now;
      in.rc.valid = true;
      in.rc.ndt_switch = ndt_switch;
    }
    return in;
  }

  // The world reacts to the step's outputs and advances by one step.
  void apply(const Output &o) {
    now += static_cast<uint64_t>(kDt * 1e6);
    if (o.arm.publish) {
      commanded = o.arm.mode;
      setpoint_position = o.arm.position;
      commanded_force = o.arm.force;
    }
    if (arm_follows) arm_mode = commanded;
    stepArm();
    stepFt(o);
    stepPump(o);
    stepGauge();
  }

  void stepArm() {
    const bool holding = arm_holds_always || (!tared && arm_mode != ArmMode::Idle);
    const bool wall = std::isfinite(wall_x);
    if (holding) return;
    switch (arm_mode) {
      case ArmMode::Home: {
        lambda = 0.0;
        const Eigen::Vector3d d = home_tip - tip;
        tip += d.norm() > 0.1 * kDt ? d.normalized() * 0.1 * kDt : d;
        break;
      }
      case ArmMode::Contact:
        if (!wall || tip.x() < wall_x - 1e-9) {
          tip.x() += 0.05 * kDt;
          if (wall && tip.x() > wall_x) tip.x() = wall_x;
          lambda = 0.0;
        } else {
          lambda += (commanded_force - lambda) * std::min(1.0, kDt / 0.1);
          lambda = std::min(lambda, force_cap);
        }
        break;
      case ArmMode::Retract:
        lambda = std::max(0.0, lambda - 2.0 * kDt);
        if (lambda < 0.2) {
          const Eigen::Vector3d d = setpoint_position - tip;
          tip += d.norm() > 0.05 * kDt ? d.normalized() * 0.05 * kDt : d;
          lambda = 0.0;
        }
        break;
      default:
        break;
    }
    contact = lambda >= 0.5 && arm_mode == ArmMode::Contact;
  }

  void stepFt(const Output &o) {
    if (o.tare.publish) {
      pending_tare = o.tare.command_id;
      tare_steps = 1;
      ++tare_requests;
    }
    if (tare_steps == 0 && pending_tare != 0) {
      tare_id = pending_tare;
      tare_state = TareState::Collecting;
    }
    if (tare_steps == -4 && pending_tare != 0) {
      const size_t k = tare_requests - 1;
      tare_state = k < tare_outcomes.size() ? tare_outcomes[k] : TareState::Done;
      if (tare_state == TareState::Done) tared = true;
      pending_tare = 0;
    }
    if (pending_tare != 0) --tare_steps;
  }

  void stepPump(const Output &o) {
    if (!pump_alive) return;
    if (o.pump.publish) {
      pump_id = o.pump.command_id;
      pump_received = now;
      if (o.pump.run && !pump_empty) {
        pump_running = true;
        pump_left = o.pump.duration;
        pump_ran = 0.0;
        ++pump_runs;
      } else {
        pump_running = false;
      }
    } else if (pump_running) {
      pump_received = now;
      pump_left -= kDt;
      pump_ran += kDt;
      if (pump_left <= 1e-9) pump_running = false;
    }
  }

  void stepGauge() {
    gauge_fresh = false;
    gauge_clock += kDt;
    if (!gauge_alive || gauge_clock < 0.25 - 1e-9) return;
    gauge_clock = 0.0;
    gauge_fresh = true;
    ++gauge_count;
    gauge_valid = gauge_reads && contact && std::abs(lambda - kFd) < 0.3;
    gauge_value = gauge_valid ? thickness + ((gauge_count % 2) ? gauge_noise : -gauge_noise) : kNaN;
  }
};

// Invariants every output must satisfy.
void checkOutput(const Output &o, const Config &c) {
  ASSERT_TRUE(o.arm.position.allFinite());
  ASSERT_TRUE(o.arm.orientation.coeffs().allFinite());
  ASSERT_TRUE(std::isfinite(o.arm.force));
  ASSERT_GE(o.arm.force, 0.0);
  ASSERT_LE(o.arm.force, c.force_setpoint_n + 1e-12);
  if (o.arm.mode != ArmMode::Contact) {
    ASSERT_EQ(o.arm.force, 0.0);
  }
  ASSERT_TRUE(std::isfinite(o.status.progress));
  ASSERT_GE(o.status.progress, 0.0);
  ASSERT_LE(o.status.progress, 1.0);
  ASSERT_TRUE(std::isfinite(o.pump.duration));
  if (o.record) {
    const MeasurementRecord &r = *o.record;
    if (!r.ok) {
      ASSERT_TRUE(std::isnan(r.thickness_mean_mm) && std::isnan(r.thickness_std_mm) && std::isnan(r.thickness_min_mm) &&
                  std::isnan(r.thickness_max_mm));
      ASSERT_NE(r.reason_code, 0);
    } else {
      ASSERT_TRUE(std::isfinite(r.thickness_mean_mm));
      ASSERT_EQ(r.reason_code, 0);
    }
  }
}

class Harness {
 public:
  explicit Harness(Config c = Config{}) : config(c), mission(c) {}

  const Output &step(std::vector<CommandRequest> commands = {}) {
    const Output &o = mission.step(world.input(), commands);
    checkOutput(o, config);
    if (phases.empty() || phases.back() != o.status.phase) phases.push_back(o.status.phase);
    if (o.record) records.push_back(*o.record);
    for (const CommandResult &r : o.results) results.push_back(r);
    for (const LogLine &l : o.log) log.push_back(l.text);
    modes.push_back(o.arm.mode);
    world.apply(o);
    return o;
  }
  // Steps until pred() or `seconds`; returns whether pred() became true.
  bool runUntil(const std::function<bool()> &pred, double seconds) {
    const int n = static_cast<int>(seconds / kDt);
    for (int i = 0; i < n; ++i) {
      if (pred()) return true;
      step();
    }
    return pred();
  }
  bool runUntilPhase(Phase p, double seconds = 30.0) {
    return runUntil([&] { return mission.status().phase == p; }, seconds);
  }
  bool runUntilIdle(double seconds = 60.0) {
    return runUntil([&] { return !mission.status().active; }, seconds);
  }
  CommandResult command(Action a, Source s = Source::Shell, int64_t point = -1) {
    const Output &o = step({CommandRequest{a, s, point, 7}});
    EXPECT_FALSE(o.results.empty());
    return o.results.empty() ? CommandResult{} : o.results.back();
  }
  void settle(double seconds = 1.0) { runUntil([] { return false; }, seconds); }
  void start() {
    settle(0.2);
    const CommandResult r = command(Action::Start);
    ASSERT_TRUE(r.accepted) << r.message;
  }
  std::string logText() const {
    std::string s;
    for (const std::string &l : log) s += l + "\n";
    return s;
  }

  Config config;
  NdtMission mission;
  World world;
  std::vector<Phase> phases;
  std::vector<MeasurementRecord> records;
  std::vector<CommandResult> results;
  std::vector<std::string> log;
  std::vector<ArmMode> modes;
};

// Runs one cycle up to phase `p` (from a fresh harness).
void reach(Harness &h, Phase p) {
  h.start();
  ASSERT_TRUE(h.runUntilPhase(p)) << "never reached " << toString(p) << "\n" << h.logText();
}

// Abort expectations: the reason, one failed record without thickness, retract (if the probe
// may touch) then home, then IDLE with no force commanded.
void expectAbortEndsHome(Harness &h, Reason reason, bool retract_first) {
  ASSERT_TRUE(h.runUntilIdle(40.0)) << h.logText();
  EXPECT_EQ(h.mission.status().last_reason, reason) << toString(h.mission.status().last_reason) << "\n" << h.logText();
  ASSERT_EQ(h.records.size(), 1u);
  EXPECT_FALSE(h.records[0].ok);
  EXPECT_EQ(h.records[0].reason_code, static_cast<uint8_t>(reason));
  EXPECT_EQ(h.records[0].reason, toString(reason));
  EXPECT_EQ(h.mission.status().cycles_failed, 1);
  EXPECT_EQ(h.mission.status().cycles_ok, 0);
  EXPECT_NE(std::find(h.phases.begin(), h.phases.end(), Phase::Abort), h.phases.end());
  // After the abort started: Retract (if touching) then Home, never Contact again.
  const auto first = std::find(h.phases.begin(), h.phases.end(), Phase::Abort);
  EXPECT_EQ(std::find(first, h.phases.end(), Phase::Contact), h.phases.end());
  const bool saw_retract = std::find(h.modes.begin(), h.modes.end(), ArmMode::Retract) != h.modes.end();
  bool saw_home_after = false;
  for (size_t i = h.modes.size(); i-- > 0;) {
    if (h.modes[i] == ArmMode::Home) saw_home_after = true;
    if (h.modes[i] == ArmMode::Retract || h.modes[i] == ArmMode::Contact) break;
  }
  EXPECT_EQ(saw_retract, retract_first);
  EXPECT_TRUE(saw_home_after || !h.world.arm_alive);
  EXPECT_EQ(h.modes.back(), ArmMode::Idle);
  EXPECT_DOUBLE_EQ(h.mission.output().arm.force, 0.0);
}

}  // namespace

// ---------------------------------------------------------------- nominal cycle

TEST(NdtMission, NominalCycleVisitsEveryPhaseInOrderAndRecordsTheThickness) {
  Harness h;
  h.start();
  ASSERT_TRUE(h.runUntilIdle(60.0)) << h.logText();
  const std::vector<Phase> expected{Phase::Idle,    Phase::Home,    Phase::Prime,   Phase::Tare, Phase::Approach,
                                    Phase::Contact, Phase::Measure, Phase::Retract, Phase::Home, Phase::Idle};
  EXPECT_EQ(h.phases, expected) << h.logText();
  ASSERT_EQ(h.records.size(), 1u);
  const MeasurementRecord &r = h.records[0];
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.reason, "none");
  EXPECT_NEAR(r.thickness_mean_mm, 19.0, 0.02);
  EXPECT_GE(r.sample_count, 5);
  EXPECT_LE(r.thickness_max_mm - r.thickness_min_mm, 0.1 + 1e-9);
  EXPECT_EQ(r.echo_count, 3);
  EXPECT_DOUBLE_EQ(r.velocity_m_s, 5920.0);
  EXPECT_NEAR(r.force_mean_n, kFd, 0.3);
  EXPECT_LT(r.force_rmse_n, 0.3);
  EXPECT_NEAR(r.alignment_error_deg, 0.0, 1e-6);
  EXPECT_EQ(r.point_id, 0u);
  EXPECT_EQ(r.cycle, 1);
  EXPECT_EQ(r.source, "shell");
  EXPECT_GT(r.window_end_us, r.window_start_us);
  EXPECT_LE(r.window_end_us - r.window_start_us, 2'000'000u);
  EXPECT_GT(r.window_start_us, r.cycle_start_us);
  EXPECT_NEAR(r.base_position_ned_m[2], -1.5, 1e-12);
  EXPECT_NEAR(r.base_drift_max_m, 0.0, 1e-12);
  // Tip in NED: identity mount and attitude put it at vehicle + tip (at the wall).
  EXPECT_NEAR(r.ee_position_ned_m[0], 0.40, 1e-9);
  EXPECT_NEAR(r.ee_position_ned_m[2], -1.5 + 0.10, 1e-9);
  EXPECT_EQ(h.mission.status().cycles_ok, 1);
  EXPECT_EQ(h.mission.status().cycles_failed, 0);
  EXPECT_EQ(h.mission.status().last_reason, Reason::None);
  EXPECT_EQ(h.world.pump_runs, 1);
  EXPECT_EQ(h.world.tare_requests, 1u);
  EXPECT_EQ(h.modes.back(), ArmMode::Idle);
}

TEST(NdtMission, NoArmSetpointIsPublishedBeforeTheFirstCycle) {
  Harness h;
  for (int i = 0; i < 50; ++i) EXPECT_FALSE(h.step().arm.publish);
  h.command(Action::Start);
  EXPECT_TRUE(h.mission.output().arm.publish);
  EXPECT_EQ(h.mission.output().arm.mode, ArmMode::Home);
}

TEST(NdtMission, EveryPhaseChangeLogsOneLine) {
  Harness h;
  h.start();
  ASSERT_TRUE(h.runUntilIdle());
  int transitions = 0;
  for (const std::string &l : h.log) transitions += l.find(" -> ") != std::string::npos;
  EXPECT_EQ(transitions, static_cast<int>(h.phases.size()) - 1) << h.logText();
}

TEST(NdtMission, PoseIsLatchedFromTheRestingTipAndForceRampsAtTheConfiguredRate) {
  Harness h;
  reach(h, Phase::Approach);
  const Output &o = h.step();
  EXPECT_EQ(o.arm.mode, ArmMode::Contact);
  EXPECT_TRUE(o.arm.position.isApprox(h.world.home_tip));
  EXPECT_DOUBLE_EQ(o.arm.force, h.config.touch_force_n);
  ASSERT_TRUE(h.runUntilPhase(Phase::Contact));
  double last = h.mission.output().arm.force;
  int rising = 0;
  while (h.mission.status().phase == Phase::Contact) {
    const double f = h.step().arm.force;
    EXPECT_LE(f - last, h.config.force_rate_n_s * kDt + 1e-9);
    EXPECT_GE(f, last - 1e-12);
    rising += f > last;
    last = f;
    EXPECT_TRUE(h.mission.output().arm.position.isApprox(h.world.home_tip));
  }
  EXPECT_GT(rising, 10);
  EXPECT_DOUBLE_EQ(last, kFd);
}

TEST(NdtMission, RetractGoesBackToTheLatchedPoseThenHome) {
  Harness h;
  reach(h, Phase::Retract);
  EXPECT_EQ(h.mission.output().arm.mode, ArmMode::Retract);
  EXPECT_DOUBLE_EQ(h.mission.output().arm.force, 0.0);
  ASSERT_TRUE(h.runUntilPhase(Phase::Home));
  EXPECT_LT(h.world.lambda, h.config.free_force_n);
  EXPECT_LE((h.world.tip - h.world.home_tip).norm(), h.config.position_tolerance_m + 1e-9);
}

// ---------------------------------------------------------------- commands and counters

TEST(NdtMission, NextRunsAnotherCycleOnTheSamePointAndStartANewPoint) {
  Harness h;
  h.start();
  ASSERT_TRUE(h.runUntilIdle());
  ASSERT_TRUE(h.command(Action::Next).accepted);
  ASSERT_TRUE(h.runUntilIdle());
  ASSERT_TRUE(h.command(Action::Start).accepted);
  ASSERT_TRUE(h.runUntilIdle());
  ASSERT_TRUE(h.command(Action::Next, Source::Command, 42).accepted);
  ASSERT_TRUE(h.runUntilIdle());
  ASSERT_EQ(h.records.size(), 4u);
  EXPECT_EQ(h.records[0].point_id, 0u);
  EXPECT_EQ(h.records[0].cycle, 1);
  EXPECT_EQ(h.records[1].point_id, 0u);
  EXPECT_EQ(h.records[1].cycle, 2);
  EXPECT_EQ(h.records[2].point_id, 1u);
  EXPECT_EQ(h.records[2].cycle, 1);
  EXPECT_EQ(h.records[3].point_id, 42u);
  EXPECT_EQ(h.records[3].cycle, 1);
  EXPECT_EQ(h.records[3].source, "command");
  EXPECT_EQ(h.mission.status().cycles_ok, 4);
}

TEST(NdtMission, NextBeforeAnyCycleStartsPointZero) {
  Harness h;
  h.settle(0.2);
  ASSERT_TRUE(h.command(Action::Next).accepted);
  EXPECT_EQ(h.mission.status().point_id, 0u);
  EXPECT_EQ(h.mission.status().cycle, 1);
}

TEST(NdtMission, StartOrNextDuringACycleIsRefusedAsBusy) {
  Harness h;
  reach(h, Phase::Tare);
  for (Action a : {Action::Start, Action::Next}) {
    const CommandResult r = h.command(a);
    EXPECT_FALSE(r.accepted);
    EXPECT_NE(r.message.find("busy"), std::string::npos);
    EXPECT_EQ(r.tag, 7u);
  }
  EXPECT_EQ(h.mission.status().phase, Phase::Tare);
}

TEST(NdtMission, AbortWhenIdleIsAcceptedAndChangesNothing) {
  Harness h;
  h.settle(0.2);
  const CommandResult r = h.command(Action::Abort);
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(h.mission.status().phase, Phase::Idle);
  EXPECT_TRUE(h.records.empty());
  EXPECT_EQ(h.mission.status().last_reason, Reason::None);
}

TEST(NdtMission, PointIdBeyondUint32IsRefused) {
  Harness h;
  h.settle(0.2);
  const CommandResult r = h.command(Action::Start, Source::Command, int64_t{1} << 33);
  EXPECT_FALSE(r.accepted);
  EXPECT_FALSE(h.mission.status().active);
}

TEST(NdtMission, AbortDuringTheFinalRetractKeepsTheGoodRecord) {
  Harness h;
  reach(h, Phase::Retract);
  const CommandResult r = h.command(Action::Abort, Source::Command);
  EXPECT_TRUE(r.accepted);
  ASSERT_TRUE(h.runUntilIdle());
  ASSERT_EQ(h.records.size(), 1u);
  EXPECT_TRUE(h.records[0].ok);
  EXPECT_EQ(h.mission.status().last_reason, Reason::None);
  EXPECT_EQ(h.mission.status().cycles_ok, 1);
  EXPECT_EQ(std::find(h.phases.begin(), h.phases.end(), Phase::Abort), h.phases.end());
}

TEST(NdtMission, ParametersApplyFromTheNextCycle) {
  Harness h;
  reach(h, Phase::Contact);
  Config c = h.config;
  c.force_setpoint_n = 2.0;
  c.touch_force_n = 0.8;
  ASSERT_TRUE(h.mission.setConfig(c).ok());
  ASSERT_TRUE(h.runUntilPhase(Phase::Measure));
  EXPECT_DOUBLE_EQ(h.mission.output().arm.force, kFd);  // the running cycle keeps F_D
}

TEST(NdtMission, InvalidConfigurationIsRefusedAndTheOldOneKept) {
  NdtMission m;
  Config c;
  c.force_setpoint_n = kNaN;
  EXPECT_FALSE(m.setConfig(c).ok());
  c = Config{};
  c.touch_force_n = 5.0;  // above F_D
  EXPECT_FALSE(m.setConfig(c).ok());
  c = Config{};
  c.force_max_n = 3.0;
  EXPECT_FALSE(m.setConfig(c).ok());
  c = Config{};
  c.mount_rotation(0, 0) = 2.0;
  EXPECT_FALSE(m.setConfig(c).ok());
  c = Config{};
  c.tare_tries = 0;
  EXPECT_FALSE(m.setConfig(c).ok());
  EXPECT_DOUBLE_EQ(m.config().force_setpoint_n, 3.5);
  EXPECT_TRUE(validate(Config{}).ok());
}

// ---------------------------------------------------------------- start refusals

TEST(NdtMission, StartIsRefusedUnlessHoveringWithFreshInputs) {
  struct Case {
    const char *name;
    std::function<void(World &)> spoil;
    Reason reason;
  };
  const std::vector<Case> cases{
      {"landed", [](World &w) { w.flying = false; }, Reason::NotFlying},
      {"moving", [](World &w) { w.velocity = {0.5, 0, 0}; }, Reason::NotFlying},
      {"no status", [](World &w) { w.status_alive = false; }, Reason::NotFlying},
      {"rc lost", [](World &w) { w.rc_lost = true; }, Reason::RcLoss},
      {"vision lost", [](World &w) { w.vision_lost = true; }, Reason::VisionLoss},
      {"no pose", [](World &w) { w.pose_alive = false; }, Reason::VisionLoss},
      {"nan pose", [](World &w) { w.position.x() = kNaN; }, Reason::VisionLoss},
      {"battery low", [](World &w) { w.battery = 0.1; }, Reason::LowBattery},
      {"battery warning", [](World &w) { w.battery_warning = 2; }, Reason::LowBattery},
      {"no arm", [](World &w) { w.arm_alive = false; }, Reason::ArmFault},
      {"nan tip", [](World &w) { w.tip.y() = kNaN; }, Reason::ArmFault},
      {"nan force", [](World &w) { w.lambda = kNaN; }, Reason::ArmFault},
      {"ft stale", [](World &w) { w.ft_stale = true; }, Reason::FtStale},
      {"ft silent", [](World &w) { w.ft_alive = false; }, Reason::FtStale},
      {"ft nan", [](World &w) { w.ft_not_finite = true; }, Reason::FtStale},
      {"ft saturated", [](World &w) { w.ft_saturated = true; }, Reason::FtSaturated},
  };
  for (const Case &c : cases) {
    Harness h;
    c.spoil(h.world);
    h.settle(0.4);
    const CommandResult r = h.command(Action::Start);
    EXPECT_FALSE(r.accepted) << c.name;
    EXPECT_EQ(r.reason, c.reason) << c.name << ": " << r.message;
    EXPECT_EQ(h.mission.status().last_reason, c.reason) << c.name;
    EXPECT_FALSE(h.mission.status().active) << c.name;
    EXPECT_TRUE(h.records.empty()) << c.name;
    for (int i = 0; i < 20; ++i) EXPECT_FALSE(h.step().arm.publish) << c.name << ": the arm was commanded";
  }
}

TEST(NdtMission, BenchModeStartsOnTheGroundWithoutAVehicle) {
  Config c;
  c.require_flying = false;
  Harness h(c);
  h.world.flying = false;
  h.world.status_alive = false;
  h.world.pose_alive = false;
  h.start();
  ASSERT_TRUE(h.runUntilIdle());
  ASSERT_EQ(h.records.size(), 1u);
  EXPECT_TRUE(h.records[0].ok);
  EXPECT_TRUE(std::isnan(h.records[0].base_position_ned_m[0]));
}

// ---------------------------------------------------------------- HOME, PRIME, TARE

TEST(NdtMission, HomeNotSettledInTimeIsAnArmFaultWithoutRetract) {
  Harness h;
  h.world.arm_follows = false;  // reports IDLE forever: never "at home"
  h.world.arm_mode = ArmMode::Home;
  h.world.tip = h.world.home_tip;
  Config c;
  c.home_timeout_s = 1.0;
  c.stale_timeout_s = 5.0;  // keep the mode check out of the way
  ASSERT_TRUE(h.mission.setConfig(c).ok());
  h.world.arm_mode = ArmMode::Idle;
  h.start();
  expectAbortEndsHome(h, Reason::ArmFault, false);
}

TEST(NdtMission, ArmExecutingAnotherModeIsAnArmFault) {
  Harness h;
  h.world.arm_follows = false;
  h.start();
  expectAbortEndsHome(h, Reason::ArmFault, false);
  EXPECT_NE(h.logText().find("commanded"), std::string::npos) << h.logText();
}

TEST(NdtMission, ArmHoldingForAnotherReasonIsAnArmFault) {
  Harness h;
  h.world.tared = true;
  reach(h, Phase::Approach);
  h.world.arm_holds_always = true;
  expectAbortEndsHome(h, Reason::ArmFault, true);
}

TEST(NdtMission, HoldForAnUntaredFtInFreeAirIsNotAFault) {
  Harness h;  // tared false: the arm holds until the tare
  h.start();
  ASSERT_TRUE(h.runUntilPhase(Phase::Approach)) << h.logText();
  EXPECT_TRUE(h.world.tared);
}

TEST(NdtMission, ZeroPrimeDurationSkipsPrime) {
  Config c;
  c.prime_duration_s = 0.0;
  Harness h(c);
  h.start();
  ASSERT_TRUE(h.runUntilIdle());
  EXPECT_EQ(std::find(h.phases.begin(), h.phases.end(), Phase::Prime), h.phases.end());
  EXPECT_EQ(h.world.pump_runs, 0);
  EXPECT_TRUE(h.records.at(0).ok);
}

TEST(NdtMission, PrimeSendsOneDoseOfTheConfiguredDuration) {
  Harness h;
  reach(h, Phase::Prime);
  EXPECT_TRUE(h.world.pump_running);
  EXPECT_DOUBLE_EQ(h.world.pump_left + h.world.pump_ran, h.config.prime_duration_s);
  EXPECT_EQ(h.mission.output().arm.mode, ArmMode::Home);
  ASSERT_TRUE(h.runUntilPhase(Phase::Tare));
  EXPECT_NEAR(h.world.pump_ran, h.config.prime_duration_s, 1e-9);
}

TEST(NdtMission, EmptyPumpFailsWithPumpFailed) {
  Harness h;
  h.world.pump_empty = true;
  h.start();
  expectAbortEndsHome(h, Reason::PumpFailed, false);
}

TEST(NdtMission, SilentPumpFailsWithPumpFailedAfterDoseAndTimeout) {
  Harness h;
  h.world.pump_alive = false;
  reach(h, Phase::Prime);
  const uint64_t t0 = h.world.now;
  expectAbortEndsHome(h, Reason::PumpFailed, false);
  (void)t0;
}

TEST(NdtMission, AbortDuringPrimeStopsThePump) {
  Harness h;
  reach(h, Phase::Prime);
  ASSERT_TRUE(h.world.pump_running);
  h.command(Action::Abort, Source::Command);
  EXPECT_FALSE(h.world.pump_running);
  expectAbortEndsHome(h, Reason::CommandAbort, false);
}

TEST(NdtMission, TareRefusedThenRetriedSucceeds) {
  Harness h;
  h.world.tare_outcomes = {TareState::RefusedMoving, TareState::RefusedNoisy};
  h.start();
  ASSERT_TRUE(h.runUntilIdle()) << h.logText();
  EXPECT_EQ(h.world.tare_requests, 3u);
  ASSERT_EQ(h.records.size(), 1u);
  EXPECT_TRUE(h.records[0].ok);
  EXPECT_NE(h.logText().find("tare try 1 failed (refused: arm moving)"), std::string::npos) << h.logText();
}

TEST(NdtMission, TareRefusedEveryTryFailsWithTareFailed) {
  Harness h;
  h.world.tare_outcomes = {TareState::RefusedMoving, TareState::RefusedMoving, TareState::RefusedMoving};
  h.start();
  expectAbortEndsHome(h, Reason::TareFailed, false);
  EXPECT_EQ(h.world.tare_requests, 3u);
}

TEST(NdtMission, TareWithoutAnAnswerTimesOutEachTry) {
  Config c;
  c.tare_timeout_s = 1.0;
  Harness h(c);
  h.world.tared = true;
  h.world.ft_alive = true;
  h.world.tare_outcomes = {};
  reach(h, Phase::Tare);
  h.world.tare_steps = -100;  // the F/T never acknowledges
  h.world.pending_tare = 0;
  // Swallow every request: the sensor never answers.
  const auto silent = [&] {
    h.world.pending_tare = 0;
    return !h.mission.status().active;
  };
  ASSERT_TRUE(h.runUntil(silent, 20.0));
  EXPECT_EQ(h.mission.status().last_reason, Reason::TareFailed);
  EXPECT_EQ(h.world.tare_requests, 3u);
}

TEST(NdtMission, TareIsNotRequestedWhileTheArmMoves) {
  Harness h;
  reach(h, Phase::Tare);
  // The tip keeps moving (1 cm per step): no request may go out.
  const size_t before = h.world.tare_requests;
  for (int i = 0; i < 40; ++i) {
    h.world.tip.y() += 0.01;
    h.step();
  }
  EXPECT_EQ(h.world.tare_requests, before);
}

// ---------------------------------------------------------------- APPROACH, CONTACT, MEASURE

TEST(NdtMission, NoSurfaceWithinTheApproachDistanceIsNoContact) {
  Harness h;
  h.world.wall_x = kNaN;
  h.start();
  expectAbortEndsHome(h, Reason::NoContact, true);
  EXPECT_LE(h.world.tip.x() - h.world.home_tip.x(), h.config.approach_distance_m + 0.05 * kDt + 1e-9);
}

TEST(NdtMission, NoSurfaceWithinTheApproachTimeoutIsNoContact) {
  Config c;
  c.approach_timeout_s = 0.5;
  Harness h(c);
  h.world.wall_x = kNaN;
  h.start();
  expectAbortEndsHome(h, Reason::NoContact, true);
}

// The first touch bounces (shorter than touch_time_s) and the arm latches the loss, holding the
// probe where it lost the wall: the cycle ends at once as contact_lost, not after the approach
// timeout as no_contact (seen in the calm sortie: W-03 waited 15 s next to the wall).
TEST(NdtMission, ABounceAtTheFirstTouchIsContactLostAtOnce) {
  Harness h;
  h.world.wall_x = kNaN;  // free air: the arm advances
  h.start();
  ASSERT_TRUE(h.runUntilPhase(Phase::Approach, 20.0)) << h.logText();
  h.settle(0.5);
  ASSERT_EQ(h.mission.status().phase, Phase::Approach);
  h.world.contact_lost = true;  // the arm's latched flag after a bounce
  int steps = 0;
  while (h.mission.status().phase == Phase::Approach && steps < 1000) {
    h.step();
    ++steps;
  }
  EXPECT_LT(steps * kDt, 0.2);
  expectAbortEndsHome(h, Reason::ContactLost, true);
}

TEST(NdtMission, MeasureWaitsForConsistentSamples) {
  Harness h;
  h.world.gauge_noise = 0.2;  // spread 0.4 mm > 0.1 mm tolerance
  reach(h, Phase::Measure);
  h.settle(5.0);
  EXPECT_EQ(h.mission.status().phase, Phase::Measure);
  h.world.gauge_noise = 0.02;
  ASSERT_TRUE(h.runUntilPhase(Phase::Retract, 10.0));
  EXPECT_TRUE(h.records.at(0).ok);
  EXPECT_LE(h.records[0].thickness_max_mm - h.records[0].thickness_min_mm, 0.1 + 1e-9);
}

TEST(NdtMission, SilentGaugeReseatsThenFailsWithNoReadingAndNoThickness) {
  Config c;
  c.measure_timeout_s = 2.0;
  Harness h(c);
  h.world.gauge_reads = false;
  h.start();
  ASSERT_TRUE(h.runUntilIdle(80.0)) << h.logText();
  EXPECT_EQ(h.mission.status().last_reason, Reason::NoReading);
  ASSERT_EQ(h.records.size(), 1u);
  const MeasurementRecord &r = h.records[0];
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(std::isnan(r.thickness_mean_mm));
  EXPECT_EQ(r.reseats, 2);
  EXPECT_EQ(r.sample_count, 0);
  EXPECT_GT(r.no_reading_count, 0);
  // The force went down by reseatDrop and back up twice.
  int reseat_lines = 0;
  for (const std::string &l : h.log) reseat_lines += l.find("-> CONTACT (re-seat") != std::string::npos;
  EXPECT_EQ(reseat_lines, 2);
}

TEST(NdtMission, AReseatThatGetsAReadingSucceeds) {
  Config c;
  c.measure_timeout_s = 2.0;
  Harness h(c);
  h.world.gauge_reads = false;
  reach(h, Phase::Measure);
  ASSERT_TRUE(h.runUntil([&] { return h.mission.status().reseats == 1; }, 5.0));
  // During the re-seat the force command ramps down to F_D − drop and back.
  double lowest = kFd;
  while (h.mission.status().phase == Phase::Contact) lowest = std::min(lowest, h.step().arm.force);
  EXPECT_NEAR(lowest, kFd - c.reseat_drop_n, 1e-9);
  h.world.gauge_reads = true;
  ASSERT_TRUE(h.runUntilIdle());
  ASSERT_EQ(h.records.size(), 1u);
  EXPECT_TRUE(h.records[0].ok);
  EXPECT_EQ(h.records[0].reseats, 1);
}

TEST(NdtMission, AForceThatNeverSeatsGoesToMeasureAfterTheContactTimeoutThenFails) {
  Config c;
  c.contact_timeout_s = 2.0;
  c.measure_timeout_s = 2.0;
  c.reseats = 0;
  Harness h(c);
  h.world.force_cap = 2.5;  // 1 N short of F_D: never within the 0.5 N tolerance
  h.start();
  ASSERT_TRUE(h.runUntilPhase(Phase::Measure)) << h.logText();
  EXPECT_NE(h.logText().find("force not settled"), std::string::npos) << h.logText();
  ASSERT_TRUE(h.runUntilIdle());
  EXPECT_EQ(h.mission.status().last_reason, Reason::NoReading);  // samples at the wrong force never count
  ASSERT_EQ(h.records.size(), 1u);
  EXPECT_NEAR(h.records[0].force_mean_n, 2.5, 1e-6);
  EXPECT_NEAR(h.records[0].force_rmse_n, 1.0, 1e-6);
}

TEST(NdtMission, TheFinalLegEndsIdleEvenWhenTheArmNeverComesBack) {
  Config c;
  c.retract_timeout_s = 1.0;
  c.home_timeout_s = 1.0;
  Harness h(c);
  reach(h, Phase::Retract);
  h.world.arm_follows = false;  // stuck in CONTACT: the retract never completes, home never settles
  ASSERT_TRUE(h.runUntilIdle(10.0));
  EXPECT_NE(h.logText().find("retract incomplete"), std::string::npos) << h.logText();
  EXPECT_NE(h.logText().find("arm not settled at home"), std::string::npos) << h.logText();
  ASSERT_EQ(h.records.size(), 1u);
  EXPECT_TRUE(h.records[0].ok);  // the measurement stands
  EXPECT_EQ(h.mission.status().cycles_ok, 1);
}

TEST(NdtMission, SamplesAtTheWrongForceAreNotAccepted) {
  Harness h;
  reach(h, Phase::Measure);
  // The gauge reads, but the mission sees the force far from F_D: nothing counts.
  for (int i = 0; i < 100; ++i) {
    h.world.lambda = 1.5;
    h.world.contact = true;
    h.world.gauge_valid = true;
    h.world.gauge_value = 19.0;
    h.mission.step(h.world.input());
    h.world.now += static_cast<uint64_t>(kDt * 1e6);
    h.world.gauge_fresh = (i % 12) == 0;
  }
  EXPECT_EQ(h.mission.status().phase, Phase::Measure);
}

TEST(NdtMission, WithASettledBandAnUnsettledForceRestartsTheWindow) {
  // The force dips 0.3 N below F_D every 0.8 s (inside the 0.5 N tolerance, outside a 0.15 N
  // band): the gauge keeps reading, but no window of settled force completes.
  Config c;
  c.settled_band_n = 0.15;
  c.settled_wait_s = 20.0;
  c.measure_timeout_s = 30.0;
  Harness h(c);
  reach(h, Phase::Measure);
  auto dipping = [&](double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / kDt); ++i) {
      h.world.force_cap = i % static_cast<int>(0.8 / kDt) == 0 ? kFd - 0.3 : 1e9;
      h.step();
    }
    h.world.force_cap = 1e9;
  };
  dipping(5.0);
  EXPECT_EQ(h.mission.status().phase, Phase::Measure);
  EXPECT_TRUE(h.records.empty());
  // Settled: the window completes and holds only the settled force.
  ASSERT_TRUE(h.runUntilPhase(Phase::Retract, 5.0)) << h.logText();
  ASSERT_EQ(h.records.size(), 1u);
  EXPECT_TRUE(h.records[0].ok);
  EXPECT_LE(h.records[0].force_rmse_n, c.settled_band_n);
  // Without the band the same dips end up inside a window.
  Harness off;
  reach(off, Phase::Measure);
  for (int i = 0; i < static_cast<int>(5.0 / kDt) && off.records.empty(); ++i) {
    off.world.force_cap = i % static_cast<int>(0.8 / kDt) == 0 ? kFd - 0.3 : 1e9;
    off.step();
  }
  ASSERT_EQ(off.records.size(), 1u);
  EXPECT_TRUE(off.records[0].ok);
  EXPECT_GT(off.records[0].force_rmse_n, h.records[0].force_rmse_n);
  // The wait is bounded: after settled_wait_s the dips no longer restart the window.
  c.settled_wait_s = 2.0;
  Harness bounded(c);
  reach(bounded, Phase::Measure);
  for (int i = 0; i < static_cast<int>(8.0 / kDt) && bounded.records.empty(); ++i) {
    bounded.world.force_cap = i % static_cast<int>(0.8 / kDt) == 0 ? kFd - 0.3 : 1e9;
    bounded.step();
  }
  ASSERT_EQ(bounded.records.size(), 1u);
  EXPECT_TRUE(bounded.records[0].ok);
  EXPECT_GT(bounded.records[0].window_start_us, bounded.records[0].cycle_start_us);
}

TEST(NdtMission, AfterTheSettledWaitTheWindowsForceRmseMustBeWithinAWideningBand) {
  // The force stays 0.25 N below F_D (a gust pushing the base off): never in the 0.15 N band.
  // After the wait the band widens linearly to the 0.5 N tolerance at the measurement timeout,
  // and a window completes only once its force RMSE (0.25 N) is within it: 2 + 8 * 0.10 / 0.35
  // = 4.29 s into MEASURE, not at once when the wait ends (the window that starts then starts
  // right after the last unsettled force, and in a gust it is no better).
  Config c;
  c.settled_band_n = 0.15;
  c.settled_wait_s = 2.0;
  c.measure_timeout_s = 10.0;
  Harness h(c);
  h.world.force_cap = kFd - 0.25;
  reach(h, Phase::Measure);
  const uint64_t measure_start = h.world.now;
  ASSERT_TRUE(h.runUntilPhase(Phase::Retract, 12.0)) << h.logText();
  ASSERT_EQ(h.records.size(), 1u);
  const auto &r = h.records[0];
  EXPECT_TRUE(r.ok);
  const double done_s = 1e-6 * static_cast<double>(r.window_end_us - measure_start);
  EXPECT_GE(done_s, 4.29 - 0.05);
  EXPECT_LT(done_s, 4.29 + 0.3);
  EXPECT_NEAR(r.force_rmse_n, 0.25, 0.01);
  EXPECT_GE(1e-6 * static_cast<double>(r.window_start_us - measure_start), c.settled_wait_s - 0.05);
  EXPECT_EQ(r.reseats, 0);
  // Where the force sits within the band from the start, the wait and the widening change nothing.
  Harness steady(c);
  steady.world.force_cap = kFd - 0.1;
  reach(steady, Phase::Measure);
  const uint64_t steady_start = steady.world.now;
  ASSERT_TRUE(steady.runUntilPhase(Phase::Retract, 12.0));
  EXPECT_LT(1e-6 * static_cast<double>(steady.records.at(0).window_end_us - steady_start), 1.6);
}

TEST(NdtMission, MisalignedContactForceGivesTheAlignmentError) {
  Harness h;
  h.world.lateral = Eigen::Vector3d(0.0, std::tan(5.0 * M_PI / 180.0) * kFd, 0.0);
  h.start();
  ASSERT_TRUE(h.runUntilIdle());
  ASSERT_EQ(h.records.size(), 1u);
  EXPECT_NEAR(h.records[0].alignment_error_deg, 5.0, 0.3);
}

// ---------------------------------------------------------------- abort reasons during contact

struct AbortCase {
  const char *name;
  Phase phase;
  std::function<void(Harness &)> inject;
  Reason reason;
  bool retract;
};

void PrintTo(const AbortCase &c, std::ostream *os) { *os << c.name; }

class NdtAbort : public ::testing::TestWithParam<AbortCase> {};

TEST_P(NdtAbort, EndsInHomeWithTheReasonAndAFailedRecord) {
  const AbortCase &c = GetParam();
  Harness h;
  reach(h, c.phase);
  h.settle(0.1);
  c.inject(h);
  expectAbortEndsHome(h, c.reason, c.retract);
}

const std::vector<AbortCase> kAbortCases{
    {"contact_lost_contact", Phase::Contact, [](Harness &h) { h.world.wall_x = 1.0; }, Reason::ContactLost, true},
    {"contact_lost_measure", Phase::Measure, [](Harness &h) { h.world.wall_x = 1.0; }, Reason::ContactLost, true},
    {"arm_flag_contact_lost", Phase::Measure, [](Harness &h) { h.world.contact_lost = true; }, Reason::ContactLost, true},
    {"force_limit", Phase::Contact, [](Harness &h) { h.world.commanded_force = 12.0; h.world.arm_follows = false; h.world.lambda = 9.0; }, Reason::ForceLimit, true},
    {"arm_over_force_latch", Phase::Approach, [](Harness &h) { h.world.arm_aborted = true; }, Reason::ForceLimit, true},
    {"ft_stale", Phase::Measure, [](Harness &h) { h.world.ft_stale = true; }, Reason::FtStale, true},
    {"ft_silent", Phase::Contact, [](Harness &h) { h.world.ft_alive = false; }, Reason::FtStale, true},
    {"ft_nan", Phase::Measure, [](Harness &h) { h.world.ft_not_finite = true; }, Reason::FtStale, true},
    {"ft_saturated", Phase::Approach, [](Harness &h) { h.world.ft_saturated = true; }, Reason::FtSaturated, true},
    {"rc_loss", Phase::Contact, [](Harness &h) { h.world.rc_lost = true; }, Reason::RcLoss, true},
    {"vision_loss", Phase::Measure, [](Harness &h) { h.world.vision_lost = true; }, Reason::VisionLoss, true},
    {"estimate_silent", Phase::Contact, [](Harness &h) { h.world.pose_alive = false; }, Reason::VisionLoss, true},
    {"base_drift", Phase::Measure, [](Harness &h) { h.world.position.x() += 0.06; }, Reason::BaseDrift, true},
    {"low_battery", Phase::Measure, [](Harness &h) { h.world.battery = 0.05; }, Reason::LowBattery, true},
    {"battery_warning", Phase::Tare, [](Harness &h) { h.world.battery_warning = 1; }, Reason::LowBattery, false},
    {"landed", Phase::Approach, [](Harness &h) { h.world.flying = false; }, Reason::NotFlying, true},
    {"command_abort", Phase::Measure, [](Harness &h) { h.command(Action::Abort, Source::Command); }, Reason::CommandAbort, true},
    {"shell_abort", Phase::Home, [](Harness &h) { h.command(Action::Abort, Source::Shell); }, Reason::CommandAbort, false},
    {"arm_silent", Phase::Contact, [](Harness &h) { h.world.arm_alive = false; }, Reason::ArmFault, true},
    {"arm_nan_tip", Phase::Measure, [](Harness &h) { h.world.tip.x() = kNaN; }, Reason::ArmFault, true},
    {"arm_hold", Phase::Contact, [](Harness &h) { h.world.arm_holds_always = true; }, Reason::ArmFault, true},
};

INSTANTIATE_TEST_SUITE_P(Reasons, NdtAbort, ::testing::ValuesIn(kAbortCases),
                         [](const ::testing::TestParamInfo<AbortCase> &i) { return std::string(i.param.name); });

TEST(NdtMission, EveryAbortReasonHasAName) {
  for (int r = 1; r <= static_cast<int>(Reason::NoContact); ++r) {
    EXPECT_STRNE(toString(static_cast<Reason>(r)), "?") << r;
  }
}

TEST(NdtMission, AbortInFreeAirGoesHomeWithoutRetract) {
  Harness h;
  reach(h, Phase::Tare);
  h.command(Action::Abort, Source::Command);
  EXPECT_EQ(h.mission.output().arm.mode, ArmMode::Home);
  expectAbortEndsHome(h, Reason::CommandAbort, false);
}

TEST(NdtMission, OnlyTheFirstAbortReasonIsRecorded) {
  Harness h;
  reach(h, Phase::Measure);
  h.world.ft_stale = true;
  h.step();
  h.world.vision_lost = true;
  h.command(Action::Abort, Source::Command);
  expectAbortEndsHome(h, Reason::FtStale, true);
}

TEST(NdtMission, AbortWithTheArmSilentStillEndsIdle) {
  Harness h;
  reach(h, Phase::Measure);
  h.world.arm_alive = false;
  ASSERT_TRUE(h.runUntilIdle(40.0));
  EXPECT_EQ(h.mission.status().last_reason, Reason::ArmFault);
  EXPECT_NE(h.logText().find("not confirmed home"), std::string::npos) << h.logText();
}

// ---------------------------------------------------------------- RC switch

TEST(RcSwitch, EdgesNeedASeenOppositeLevelWithHysteresis) {
  RcSwitch s;
  EXPECT_EQ(s.update(true, 1.0), RcSwitch::Edge::None);  // boot with the switch on: no start
  EXPECT_EQ(s.update(true, 0.2), RcSwitch::Edge::None);  // middle band keeps the level
  EXPECT_TRUE(s.on());
  EXPECT_EQ(s.update(true, -1.0), RcSwitch::Edge::Falling);
  EXPECT_EQ(s.update(true, 0.4), RcSwitch::Edge::None);
  EXPECT_EQ(s.update(true, 0.9), RcSwitch::Edge::Rising);
  EXPECT_EQ(s.update(false, 0.9), RcSwitch::Edge::None);  // loss
  EXPECT_FALSE(s.known());
  EXPECT_EQ(s.update(true, -1.0), RcSwitch::Edge::None);  // first value after the loss: level only
  EXPECT_EQ(s.update(true, 1.0), RcSwitch::Edge::Rising);
  EXPECT_EQ(s.update(true, kNaN), RcSwitch::Edge::None);
  EXPECT_FALSE(s.known());
}

TEST(NdtMission, RcSwitchOnStartsAndOffDuringACycleIsAPilotAbort) {
  Harness h;
  h.settle(0.2);
  h.world.ndt_switch = 1.0;
  h.step();
  EXPECT_TRUE(h.mission.status().active);
  EXPECT_EQ(h.mission.status().source, Source::Rc);
  ASSERT_TRUE(h.runUntilPhase(Phase::Contact));
  h.world.ndt_switch = -1.0;
  expectAbortEndsHome(h, Reason::PilotAbort, true);
  EXPECT_EQ(h.records[0].source, "rc");
}

TEST(NdtMission, RcSwitchOffAfterACompletedCycleDoesNothing) {
  Harness h;
  h.settle(0.2);
  h.world.ndt_switch = 1.0;
  h.step();
  ASSERT_TRUE(h.mission.status().active);
  ASSERT_TRUE(h.runUntilIdle());
  h.world.ndt_switch = -1.0;
  h.settle(1.0);
  EXPECT_FALSE(h.mission.status().active);
  ASSERT_EQ(h.records.size(), 1u);
  EXPECT_TRUE(h.records[0].ok);
}

TEST(NdtMission, RcSwitchOnAgainNearTheSameSpotIsTheNextCycleFarIsANewPoint) {
  Harness h;
  h.settle(0.2);
  h.world.ndt_switch = 1.0;
  h.step();
  ASSERT_TRUE(h.mission.status().active);
  ASSERT_TRUE(h.runUntilIdle());
  h.world.ndt_switch = -1.0;
  h.settle(0.2);
  h.world.position.y() += 0.1;  // within NDT_PT_RAD
  h.world.ndt_switch = 1.0;
  h.step();
  ASSERT_TRUE(h.mission.status().active);
  ASSERT_TRUE(h.runUntilIdle());
  h.world.ndt_switch = -1.0;
  h.settle(0.2);
  h.world.position.y() += 2.0;  // elsewhere
  h.world.ndt_switch = 1.0;
  h.step();
  ASSERT_TRUE(h.mission.status().active);
  ASSERT_TRUE(h.runUntilIdle());
  ASSERT_EQ(h.records.size(), 3u);
  EXPECT_EQ(h.records[1].point_id, 0u);
  EXPECT_EQ(h.records[1].cycle, 2);
  EXPECT_EQ(h.records[2].point_id, 1u);
  EXPECT_EQ(h.records[2].cycle, 1);
}

TEST(NdtMission, RcSwitchHeldOnThroughAnRcLossDoesNotStartACycle) {
  Harness h;
  h.settle(0.2);
  h.world.rc_alive = false;
  h.settle(0.5);
  h.world.ndt_switch = 1.0;
  h.world.rc_alive = true;
  h.settle(1.0);
  EXPECT_FALSE(h.mission.status().active);
  h.world.ndt_switch = -1.0;
  h.step();
  h.world.ndt_switch = 1.0;
  h.step();
  EXPECT_TRUE(h.mission.status().active);
}

TEST(NdtMission, PilotAbortWinsOverACommandStartedCycle) {
  Harness h;
  h.world.ndt_switch = 1.0;  // on from boot: no edge
  h.settle(0.2);
  ASSERT_TRUE(h.command(Action::Start, Source::Command).accepted);
  ASSERT_TRUE(h.runUntilPhase(Phase::Approach));
  h.world.ndt_switch = -1.0;
  expectAbortEndsHome(h, Reason::PilotAbort, true);
}

// ---------------------------------------------------------------- bad input never moves the arm

TEST(NdtMission, NanEverywhereBeforeAStartNeverCommandsTheArm) {
  Harness h;
  h.world.tip.setConstant(kNaN);
  h.world.lambda = kNaN;
  h.world.position.setConstant(kNaN);
  h.world.velocity.setConstant(kNaN);
  h.world.battery = kNaN;
  h.world.ndt_switch = kNaN;
  for (int i = 0; i < 50; ++i) {
    const Output &o = h.step({CommandRequest{i % 2 ? Action::Start : Action::Next, Source::Command, -1, 0}});
    EXPECT_FALSE(o.arm.publish);
    EXPECT_FALSE(o.status.active);
  }
}

TEST(NdtMission, StaleInputsMidCycleNeverAdvanceThePhase) {
  // Each input going silent in APPROACH stops the cycle: never CONTACT or MEASURE afterwards.
  for (int which = 0; which < 3; ++which) {
    Harness h;
    reach(h, Phase::Approach);
    if (which == 0) h.world.arm_alive = false;
    if (which == 1) h.world.ft_alive = false;
    if (which == 2) h.world.pose_alive = false;
    ASSERT_TRUE(h.runUntilIdle(40.0)) << which;
    const auto approach = std::find(h.phases.begin(), h.phases.end(), Phase::Approach);
    EXPECT_EQ(std::find(approach, h.phases.end(), Phase::Contact), h.phases.end()) << which;
    EXPECT_EQ(std::find(approach, h.phases.end(), Phase::Measure), h.phases.end()) << which;
  }
}

TEST(NdtMission, RandomGarbageInputsKeepEveryOutputFiniteAndBounded) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double specials[] = {kNaN, kInf, -kInf, 1e300, -1e300, 0.0};
  auto garbage = [&](double normal) {
    const int k = static_cast<int>(rng() % 10);
    return k < 6 ? specials[k] : normal * u(rng) * 10.0;
  };
  // Point ids are integers: the extremes and small ones of both signs (casting a garbage double
  // would be undefined behaviour in the test itself, which UBSan reports).
  const int64_t special_ids[] = {std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max(), -1, 0};
  auto garbageId = [&]() -> int64_t {
    const int k = static_cast<int>(rng() % 8);
    return k < 4 ? special_ids[k] : static_cast<int64_t>(rng() % 201) - 100;
  };
  Harness h;
  int failed_records = 0;
  for (int i = 0; i < 5000; ++i) {
    Input in = h.world.input();
    if (rng() % 3 == 0) in.arm.tip_position_m.x() = garbage(1.0);
    if (rng() % 3 == 0) in.arm.contact_force_n = garbage(5.0);
    if (rng() % 3 == 0) in.ft.force.y() = garbage(5.0);
    if (rng() % 5 == 0) in.vehicle.position.z() = garbage(2.0);
    if (rng() % 5 == 0) in.vehicle.battery_remaining = garbage(1.0);
    if (rng() % 5 == 0) in.rc.ndt_switch = garbage(1.0);
    if (rng() % 7 == 0) {
      in.gauge.fresh = true;
      in.gauge.valid = rng() % 2;
      in.gauge.thickness = garbage(20.0);
      in.gauge.velocity = garbage(6000.0);
    }
    if (rng() % 11 == 0) in.arm.tip_orientation.coeffs() << garbage(1), garbage(1), garbage(1), garbage(1);
    std::vector<CommandRequest> cmds;
    if (rng() % 50 == 0) cmds.push_back({static_cast<Action>(rng() % 3), Source::Command, garbageId(), 0});
    const Output &o = h.mission.step(in, cmds);
    checkOutput(o, h.config);
    if (o.record && !o.record->ok) ++failed_records;
    h.world.apply(o);
  }
  SUCCEED() << failed_records << " failed records";
}

TEST(NdtMission, StatusChangesAreFlaggedButProgressAloneIsNot) {
  Harness h;
  h.settle(0.2);
  EXPECT_FALSE(h.step().status_changed);
  EXPECT_TRUE(h.step({CommandRequest{Action::Start, Source::Shell, -1, 0}}).status_changed);
  int changes = 0, steps = 0;
  while (h.mission.status().active) {
    changes += h.step().status_changed;
    ++steps;
    ASSERT_LT(steps, 5000);
  }
  EXPECT_LT(changes, 20);
}
