// Functional tests: ndt_mission on the real bus in lockstep against fakes of its inputs (a small
// arm that follows arm_setpoint, an F/T that answers ft_sensor_command, a pump, a gauge, a
// hovering vehicle, the RC), plus the real ft_sensor answering the tare command.
#include "NdtMissionModule.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ft_sensor/FtSensor.hpp"
#include "inspection/ReportWriter.hpp"
#include "support/FunctionalTest.hpp"
#include "ulog/log.hpp"
#include "uorb/topics/arm_joint_state.hpp"
#include "uorb/topics/sensor_ft_raw.hpp"

using namespace omnindt;
using namespace time_literals;
namespace fs = std::filesystem;

void register_module_ndt_mission(platform::ModuleRegistry &registry, platform::Shell &shell);

namespace {

constexpr hrt_abstime kStep = 10_ms;
constexpr double kDt = 0.01;

// The world around the mission, on the bus.
class FakeRig {
 public:
  void publishInputs() {
    const hrt_abstime now = hrt_absolute_time();
    arm_setpoint_s sp;
    if (setpoint_sub_.update(&sp)) {
      mode = sp.mode;
      force = sp.force;
      setpoint = Eigen::Vector3d(sp.position[0], sp.position[1], sp.position[2]);
      ++setpoints;
      modes_seen.insert(sp.mode);
      max_force = std::max(max_force, static_cast<double>(sp.force));
    }
    ft_sensor_command_s fc;
    if (ft_command_sub_.update(&fc) && fc.command == ft_sensor_command_s::COMMAND_TARE) {
      tare_id = fc.command_id;
      tare_state = ft_sensor_wrench_s::TARE_COLLECTING;
      tare_done_at = now + 100_ms;
    }
    if (tare_state == ft_sensor_wrench_s::TARE_COLLECTING && now >= tare_done_at) {
      tare_state = ft_sensor_wrench_s::TARE_DONE;
      tared = true;
    }
    couplant_pump_s pc;
    if (pump_sub_.update(&pc)) {
      pump_id = pc.command_id;
      pump_running = pc.run;
      pump_end = now + static_cast<hrt_abstime>(static_cast<double>(pc.duration) * 1e6);
      pump_duration = pc.duration;
      ++pump_commands;
    }
    if (pump_running && now >= pump_end) pump_running = false;

    // Arm: home pose at rest; MODE_CONTACT advances 5 cm/s to the wall, then the force follows.
    if (tared) {
      if (mode == arm_setpoint_s::MODE_HOME) {
        tip = home;
        lambda = 0.0;
      } else if (mode == arm_setpoint_s::MODE_CONTACT) {
        if (wall && tip.x() < wall_x) {
          tip.x() = std::min(wall_x, tip.x() + 0.05 * kDt);
        } else if (wall) {
          lambda += (static_cast<double>(force) - lambda) * 0.1;
        }
        if (!wall) lambda = 0.0;
      } else if (mode == arm_setpoint_s::MODE_RETRACT) {
        lambda = std::max(0.0, lambda - 0.04);
        if (lambda < 0.2) {
          lambda = 0.0;
          const Eigen::Vector3d d = setpoint - tip;
          tip += d.norm() > 0.0005 ? d.normalized() * 0.0005 : d;
        }
      }
    }
    arm_status_s a{};
    a.timestamp = now;
    a.mode = mode;
    for (int k = 0; k < 3; ++k) a.ee_position[k] = static_cast<float>(tip[k]);
    a.ee_q[0] = 1.f;
    a.contact_force = static_cast<float>(lambda);
    a.contact = lambda >= 0.5 && mode == arm_setpoint_s::MODE_CONTACT;
    a.hold = !tared && mode != arm_setpoint_s::MODE_IDLE;
    a.hold_reason = a.hold ? arm_status_s::HOLD_FT_INVALID : arm_status_s::HOLD_NONE;
    arm_pub_.publish(a);

    ft_sensor_wrench_s w{};
    w.timestamp = now;
    w.force[0] = static_cast<float>(-lambda);
    w.valid = tared;
    w.tared = tared;
    w.tare_state = tare_state;
    w.tare_command_id = tare_id;
    wrench_pub_.publish(w);

    if (pump_commands > 0) {
      couplant_pump_s ps{};
      ps.timestamp = now;
      ps.command_id = pump_id;
      ps.run = pump_running;
      ps.duration = pump_running ? 0.f : pump_duration;
      ps.gel_remaining = 10.f;
      pump_status_pub_.publish(ps);
    }

    if (now >= next_sample) {
      next_sample = now + 250_ms;
      thickness_sample_s t{};
      t.timestamp = t.timestamp_sample = now;
      t.valid = gauge_reads && lambda > 3.0 && lambda < 4.0;
      t.thickness = t.valid ? 19.0f + ((++samples % 2) ? 0.02f : -0.02f) : NAN;
      t.velocity = 5920.f;
      t.echo_count = 3;
      sample_pub_.publish(t);
    }

    vehicle_status_s vs{};
    vs.timestamp = now;
    vs.arming_state = flying ? vehicle_status_s::ARMING_STATE_ARMED : vehicle_status_s::ARMING_STATE_DISARMED;
    vs.nav_state = vehicle_status_s::NAVIGATION_STATE_POSCTL;
    vs.landed = !flying;
    status_pub_.publish(vs);

    vehicle_odometry_s o{};
    o.timestamp = o.timestamp_sample = now;
    o.pose_frame = vehicle_odometry_s::POSE_FRAME_NED;
    o.velocity_frame = vehicle_odometry_s::VELOCITY_FRAME_NED;
    o.position[2] = flying ? -1.5f : 0.f;  // landed: on the ground (a sortie measures heights from there)
    o.q[0] = 1.f;
    odometry_pub_.publish(o);

    if (battery >= 0.f) {
      battery_status_s b{};
      b.timestamp = now;
      b.connected = true;
      b.voltage_v = 24.f;
      b.remaining = battery;
      battery_pub_.publish(b);
    }

    manual_control_setpoint_s m{};
    m.timestamp = m.timestamp_sample = now;
    m.valid = true;
    m.aux1 = ndt_switch;
    manual_pub_.publish(m);
  }

  void command(float action, float point = -1.f, uint16_t component = 190) {
    vehicle_command_s c{};
    c.timestamp = hrt_absolute_time();
    c.command = vehicle_command_s::VEHICLE_CMD_DO_NDT;
    c.param1 = action;
    c.param2 = point;
    c.source_system = 255;
    c.source_component = component;
    command_pub_.publish(c);
  }

  // Arm and world state
  uint8_t mode{arm_setpoint_s::MODE_IDLE};
  float force{0.f};
  Eigen::Vector3d home{0.35, 0.0, 0.1}, tip{0.35, 0.0, 0.1}, setpoint{Eigen::Vector3d::Zero()};
  double lambda{0.0};
  bool wall{true};
  double wall_x{0.37};
  bool tared{false};
  uint8_t tare_state{ft_sensor_wrench_s::TARE_IDLE};
  uint32_t tare_id{0};
  hrt_abstime tare_done_at{0};
  uint32_t pump_id{0};
  bool pump_running{false};
  hrt_abstime pump_end{0};
  float pump_duration{0.f};
  int pump_commands{0};
  hrt_abstime next_sample{0};
  int samples{0};
  bool gauge_reads{true};
  bool flying{true};
  float battery{0.9f};
  float ndt_switch{-1.f};
  int setpoints{0};
  std::set<uint8_t> modes_seen;
  double max_force{0.0};

 private:
  uORB::Subscription setpoint_sub_{ORB_ID(arm_setpoint)};
  uORB::Subscription ft_command_sub_{ORB_ID(ft_sensor_command)};
  uORB::Subscription pump_sub_{ORB_ID(couplant_pump)};
  uORB::Publication<arm_status_s> arm_pub_{ORB_ID(arm_status)};
  uORB::Publication<ft_sensor_wrench_s> wrench_pub_{ORB_ID(ft_sensor_wrench)};
  uORB::Publication<couplant_pump_s> pump_status_pub_{ORB_ID(couplant_pump_status)};
  uORB::Publication<thickness_sample_s> sample_pub_{ORB_ID(thickness_sample)};
  uORB::Publication<vehicle_status_s> status_pub_{ORB_ID(vehicle_status)};
  uORB::Publication<vehicle_odometry_s> odometry_pub_{ORB_ID(vehicle_odometry)};
  uORB::Publication<battery_status_s> battery_pub_{ORB_ID(battery_status)};
  uORB::Publication<manual_control_setpoint_s> manual_pub_{ORB_ID(manual_control_setpoint)};
  uORB::Publication<vehicle_command_s> command_pub_{ORB_ID(vehicle_command)};
};

class NdtMissionModuleTest : public test::FunctionalTest {
 protected:
  void SetUp() override {
    FunctionalTest::SetUp();
    ulog::log_set_echo(false);
    std::string tmpl = (fs::temp_directory_path() / "ndt_mission_XXXXXX").string();
    dir_ = mkdtemp(tmpl.data());
    report_ = dir_ + "/inspection/report.jsonl";
    rig_ = std::make_unique<FakeRig>();
    subs_ = std::make_unique<Subs>();
  }
  void TearDown() override {
    mission_.reset();
    ft_.reset();
    rig_.reset();
    subs_.reset();
    std::error_code ec;
    fs::remove_all(dir_, ec);
    ulog::log_set_echo(true);
    FunctionalTest::TearDown();
  }
  void startMission(const std::vector<std::string> &extra = {}) {
    platform::Args args{"ndt_mission", "start", "-r", report_, "-u", OMNINDT_ARM_URDF};
    args.insert(args.end(), extra.begin(), extra.end());
    std::string error;
    mission_ = NdtMissionModule::create(shell_, args, error);
    ASSERT_NE(mission_, nullptr) << error;
  }
  // One 10 ms step: the rig publishes, the executor runs, the outputs are collected.
  void step() {
    rig_->publishInputs();
    advance(kStep);
    ndt_mission_status_s s;
    while (subs_->status.update(&s)) {
      status_ = s;
      ++statuses_;
      if (phases_.empty() || phases_.back() != s.phase) phases_.push_back(s.phase);
    }
    thickness_measurement_s m;
    while (subs_->measurement.update(&m)) measurements_.push_back(m);
    vehicle_command_ack_s a;
    while (subs_->ack.update(&a)) acks_.push_back(a);
  }
  bool runUntil(const std::function<bool()> &pred, double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / kDt); ++i) {
      if (pred()) return true;
      step();
    }
    return pred();
  }
  bool runUntilIdleAfterActive(double seconds = 60.0) {
    return runUntil([&] { return status_.active; }, 2.0) && runUntil([&] { return !status_.active; }, seconds);
  }
  std::vector<std::string> reportLines() const {
    std::ifstream in(report_);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }

  std::stringstream shell_out_;
  platform::Shell shell_{shell_out_};
  std::string dir_, report_;
  std::unique_ptr<FakeRig> rig_;
  std::unique_ptr<NdtMissionModule> mission_;
  std::unique_ptr<FtSensor> ft_;
  // Made in SetUp, after the bus reset: a subscription made before it would keep the previous
  // test's generation counter and miss the first publications.
  struct Subs {
    uORB::Subscription status{ORB_ID(ndt_mission_status)};
    uORB::Subscription measurement{ORB_ID(thickness_measurement)};
    uORB::Subscription ack{ORB_ID(vehicle_command_ack)};
  };
  std::unique_ptr<Subs> subs_;
  ndt_mission_status_s status_{};
  std::vector<uint8_t> phases_;
  std::vector<thickness_measurement_s> measurements_;
  std::vector<vehicle_command_ack_s> acks_;
  int statuses_{0};
};

}  // namespace

TEST_F(NdtMissionModuleTest, ACompanionCommandRunsAFullCycleWithAckRecordAndReportLine) {
  startMission();
  runUntil([] { return false; }, 0.3);
  rig_->command(vehicle_command_s::NDT_ACTION_START, 12.f);
  ASSERT_TRUE(runUntilIdleAfterActive()) << "phase " << int(status_.phase);
  ASSERT_FALSE(acks_.empty());
  EXPECT_EQ(acks_[0].command, vehicle_command_s::VEHICLE_CMD_DO_NDT);
  EXPECT_EQ(acks_[0].result, vehicle_command_ack_s::VEHICLE_CMD_RESULT_ACCEPTED);
  EXPECT_EQ(acks_[0].target_component, 190);
  const std::vector<uint8_t> expected{ndt_mission_status_s::PHASE_IDLE,     ndt_mission_status_s::PHASE_HOME,
                                      ndt_mission_status_s::PHASE_PRIME,    ndt_mission_status_s::PHASE_TARE,
                                      ndt_mission_status_s::PHASE_APPROACH, ndt_mission_status_s::PHASE_CONTACT,
                                      ndt_mission_status_s::PHASE_MEASURE,  ndt_mission_status_s::PHASE_RETRACT,
                                      ndt_mission_status_s::PHASE_HOME,     ndt_mission_status_s::PHASE_IDLE};
  EXPECT_EQ(phases_, expected);
  EXPECT_EQ(status_.cycles_ok, 1);
  EXPECT_EQ(status_.point_id, 12u);
  EXPECT_EQ(status_.source, ndt_mission_status_s::SOURCE_COMMAND);
  ASSERT_EQ(measurements_.size(), 1u);
  const thickness_measurement_s &m = measurements_[0];
  EXPECT_EQ(m.status, thickness_measurement_s::STATUS_OK);
  EXPECT_NEAR(m.thickness_mean, 19.0, 0.03);
  EXPECT_GE(m.sample_count, 5);
  EXPECT_NEAR(m.force_mean, 3.5, 0.3);
  EXPECT_EQ(m.point_id, 12u);
  EXPECT_GT(m.timestamp_end, m.timestamp_start);
  // Tip in NED: mount (ARM_MNT_*: 0.1, 0, 0.12) + tip at the wall, vehicle at (0, 0, -1.5).
  EXPECT_NEAR(m.ee_position[0], 0.1 + 0.37, 1e-4);
  EXPECT_NEAR(m.ee_position[2], -1.5 + 0.12 + 0.1, 1e-4);
  EXPECT_EQ(rig_->pump_commands, 1);
  EXPECT_TRUE(rig_->tared);
  EXPECT_LE(rig_->max_force, 3.5 + 1e-6);
  EXPECT_TRUE(rig_->modes_seen.count(arm_setpoint_s::MODE_CONTACT));
  EXPECT_TRUE(rig_->modes_seen.count(arm_setpoint_s::MODE_RETRACT));
  step();
  EXPECT_EQ(rig_->mode, arm_setpoint_s::MODE_IDLE);

  const Expected<inspection::ReportContents> read = inspection::readReport(report_);
  ASSERT_TRUE(read) << read.error();
  const inspection::ReportContents &c = read.value();
  ASSERT_EQ(c.records.size(), 1u);
  EXPECT_TRUE(c.records[0].ok);
  EXPECT_EQ(c.records[0].point_id, 12u);
  EXPECT_NEAR(c.records[0].thickness_mean_mm, m.thickness_mean, 1e-5);
  EXPECT_EQ(c.records[0].utc.size(), 24u);  // 2026-12-16T11:01:06.123Z
  EXPECT_EQ(mission_->report().recordsWritten(), 1u);
}

TEST_F(NdtMissionModuleTest, RcSwitchOnStartsAndOffIsAPilotAbortWithAFailedRecord) {
  startMission();
  runUntil([] { return false; }, 0.3);
  rig_->ndt_switch = 1.f;
  ASSERT_TRUE(runUntil([&] { return status_.phase == ndt_mission_status_s::PHASE_CONTACT; }, 30.0));
  EXPECT_EQ(status_.source, ndt_mission_status_s::SOURCE_RC);
  rig_->ndt_switch = -1.f;
  ASSERT_TRUE(runUntil([&] { return !status_.active; }, 30.0));
  EXPECT_EQ(status_.last_reason, ndt_mission_status_s::REASON_PILOT_ABORT);
  EXPECT_NE(std::find(phases_.begin(), phases_.end(), ndt_mission_status_s::PHASE_ABORT), phases_.end());
  ASSERT_EQ(measurements_.size(), 1u);
  EXPECT_EQ(measurements_[0].status, thickness_measurement_s::STATUS_FAILED);
  EXPECT_EQ(measurements_[0].reason, ndt_mission_status_s::REASON_PILOT_ABORT);
  EXPECT_TRUE(std::isnan(measurements_[0].thickness_mean));
  const std::vector<std::string> lines = reportLines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("\"status\":\"failed\""), std::string::npos);
  EXPECT_NE(lines[0].find("\"thickness_mean_mm\":null"), std::string::npos);
  EXPECT_NE(lines[0].find("\"reason\":\"pilot_abort\""), std::string::npos);
  EXPECT_DOUBLE_EQ(rig_->lambda, 0.0);
}

TEST_F(NdtMissionModuleTest, RefusalsAreAcknowledgedWithTheirReason) {
  startMission();
  rig_->flying = false;
  runUntil([] { return false; }, 0.3);
  rig_->command(vehicle_command_s::NDT_ACTION_START);
  rig_->command(7.f);                                       // no such action
  rig_->command(vehicle_command_s::NDT_ACTION_NEXT, 2.5f);  // not an integer point id
  rig_->command(NAN);
  runUntil([] { return false; }, 0.1);
  ASSERT_EQ(acks_.size(), 4u);
  int temporarily = 0, denied = 0;
  for (const vehicle_command_ack_s &a : acks_) {
    if (a.result == vehicle_command_ack_s::VEHICLE_CMD_RESULT_TEMPORARILY_REJECTED) {
      ++temporarily;
      EXPECT_EQ(a.result_param2, ndt_mission_status_s::REASON_NOT_FLYING);
    }
    denied += a.result == vehicle_command_ack_s::VEHICLE_CMD_RESULT_DENIED;
  }
  EXPECT_EQ(temporarily, 1);
  EXPECT_EQ(denied, 3);
  EXPECT_FALSE(status_.active);
  EXPECT_EQ(status_.last_reason, ndt_mission_status_s::REASON_NOT_FLYING);
  EXPECT_EQ(rig_->setpoints, 0);  // the arm was never commanded
}

TEST_F(NdtMissionModuleTest, ShellCommandsTravelAsVehicleCommandsFromTheShell) {
  startMission();
  runUntil([] { return false; }, 0.3);
  EXPECT_EQ(mission_->custom_command(shell_, {"ndt_mission", "start", "7"}), 0);
  runUntil([] { return false; }, 0.1);
  EXPECT_TRUE(status_.active);
  EXPECT_EQ(status_.point_id, 7u);
  EXPECT_EQ(status_.source, ndt_mission_status_s::SOURCE_SHELL);
  EXPECT_EQ(mission_->custom_command(shell_, {"ndt_mission", "next"}), 0);  // busy: refused, logged
  EXPECT_EQ(mission_->custom_command(shell_, {"ndt_mission", "abort"}), 0);
  ASSERT_TRUE(runUntil([&] { return !status_.active; }, 30.0));
  EXPECT_EQ(status_.last_reason, ndt_mission_status_s::REASON_COMMAND_ABORT);
  EXPECT_EQ(mission_->custom_command(shell_, {"ndt_mission", "start", "-3"}), 1);
  EXPECT_EQ(mission_->custom_command(shell_, {"ndt_mission", "abort", "3"}), 1);
  EXPECT_EQ(mission_->custom_command(shell_, {"ndt_mission", "start", "x"}), 1);
  EXPECT_EQ(mission_->custom_command(shell_, {"ndt_mission", "frobnicate"}), -1);
  std::stringstream status;
  mission_->print_status(status);
  EXPECT_NE(status.str().find("command_abort"), std::string::npos) << status.str();
}

TEST_F(NdtMissionModuleTest, StartOfARunningModuleThroughTheRegistryStartsACycle) {
  platform::ModuleRegistry registry;
  register_module_ndt_mission(registry, shell_);
  ASSERT_EQ(shell_.execute("ndt_mission start -r " + report_ + " -u " + OMNINDT_ARM_URDF), 0) << shell_out_.str();
  ASSERT_TRUE(registry.is_running("ndt_mission"));
  runUntil([] { return false; }, 0.3);
  EXPECT_EQ(shell_.execute("ndt_mission start 4"), 0) << shell_out_.str();
  runUntil([] { return false; }, 0.1);
  EXPECT_TRUE(status_.active);
  EXPECT_EQ(status_.point_id, 4u);
  EXPECT_EQ(shell_.execute("ndt_mission abort"), 0);
  EXPECT_NE(shell_.execute("ndt_mission start -r x"), 0);  // options only when not running
  registry.stop_all(shell_);
}

TEST_F(NdtMissionModuleTest, LowBatteryFromBatteryStatusEndsTheCycle) {
  startMission();
  runUntil([] { return false; }, 0.3);
  rig_->command(vehicle_command_s::NDT_ACTION_START);
  ASSERT_TRUE(runUntil([&] { return status_.phase == ndt_mission_status_s::PHASE_MEASURE; }, 30.0));
  rig_->battery = 0.1f;
  ASSERT_TRUE(runUntil([&] { return !status_.active; }, 30.0));
  EXPECT_EQ(status_.last_reason, ndt_mission_status_s::REASON_LOW_BATTERY);
  ASSERT_EQ(measurements_.size(), 1u);
  EXPECT_EQ(measurements_[0].status, thickness_measurement_s::STATUS_FAILED);
}

TEST_F(NdtMissionModuleTest, ParametersReachTheMissionAtTheNextCycle) {
  startMission();
  set_param("NDT_FD", 2.5);
  set_param("NDT_PRIME_T", 0.0);
  runUntil([] { return false; }, 0.3);
  rig_->gauge_reads = false;  // stay in MEASURE
  rig_->command(vehicle_command_s::NDT_ACTION_START);
  ASSERT_TRUE(runUntil([&] { return status_.phase == ndt_mission_status_s::PHASE_MEASURE; }, 30.0));
  EXPECT_NEAR(rig_->force, 2.5f, 1e-6);
  EXPECT_EQ(rig_->pump_commands, 0);
  EXPECT_EQ(std::find(phases_.begin(), phases_.end(), ndt_mission_status_s::PHASE_PRIME), phases_.end());
}

TEST_F(NdtMissionModuleTest, StatusIsPublishedAt10HzWhenNothingChanges) {
  startMission();
  runUntil([] { return false; }, 0.5);
  const int before = statuses_;
  runUntil([] { return false; }, 2.0);
  EXPECT_NEAR(statuses_ - before, 20, 2);
}

TEST_F(NdtMissionModuleTest, ARestartAppendsToTheReport) {
  startMission();
  runUntil([] { return false; }, 0.3);
  rig_->command(vehicle_command_s::NDT_ACTION_START);
  ASSERT_TRUE(runUntilIdleAfterActive());
  mission_.reset();
  // A torn record left by a kill: cut on the next start.
  { std::ofstream(report_, std::ios::app) << "{\"schema\":1,\"utc\":\"2026"; }
  startMission();
  runUntil([] { return false; }, 0.3);
  rig_->command(vehicle_command_s::NDT_ACTION_NEXT);
  ASSERT_TRUE(runUntilIdleAfterActive());
  const Expected<inspection::ReportContents> read = inspection::readReport(report_);
  ASSERT_TRUE(read) << read.error();
  const inspection::ReportContents &c = read.value();
  ASSERT_EQ(c.records.size(), 2u);
  EXPECT_EQ(c.partial_tail_bytes, 0u);
  EXPECT_TRUE(c.records[0].ok && c.records[1].ok);
}

TEST_F(NdtMissionModuleTest, AnUnwritableReportIsAnErrorNotACrash) {
  { std::ofstream(dir_ + "/blocker") << "x"; }
  report_ = dir_ + "/blocker/report.jsonl";
  startMission();
  runUntil([] { return false; }, 0.3);
  rig_->command(vehicle_command_s::NDT_ACTION_START);
  ASSERT_TRUE(runUntilIdleAfterActive());
  ASSERT_EQ(measurements_.size(), 1u) << "phases " << phases_.size() << " reason " << int(status_.last_reason);  // the topic still carries the record
  EXPECT_EQ(measurements_[0].status, thickness_measurement_s::STATUS_OK);
  EXPECT_EQ(mission_->reportErrors(), 1u);
  std::stringstream status;
  mission_->print_status(status);
  EXPECT_NE(status.str().find("1 write errors"), std::string::npos) << status.str();
}

// The real ft_sensor answers the mission's tare command and echoes its id.
TEST_F(NdtMissionModuleTest, FtSensorTaresOnFtSensorCommandAndEchoesTheId) {
  std::string error;
  ft_ = FtSensor::create(shell_, {"ft_sensor", "start", "-u", OMNINDT_ARM_URDF}, error);
  ASSERT_NE(ft_, nullptr) << error;
  uORB::Publication<sensor_ft_raw_s> raw_pub{ORB_ID(sensor_ft_raw)};
  uORB::Publication<arm_joint_state_s> joint_pub{ORB_ID(arm_joint_state)};
  uORB::Publication<ft_sensor_command_s> command_pub{ORB_ID(ft_sensor_command)};
  uORB::Subscription wrench_sub{ORB_ID(ft_sensor_wrench)};
  double joint_speed = 0.0;
  auto feed = [&](double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / 0.002); ++i) {
      arm_joint_state_s js{};
      js.timestamp = js.timestamp_sample = hrt_absolute_time();
      js.position[1] = 0.6f;
      js.position[2] = -1.2f;
      js.position[3] = 0.6f;
      js.velocity[0] = static_cast<float>(joint_speed);
      joint_pub.publish(js);
      sensor_ft_raw_s r{};
      r.timestamp = r.timestamp_sample = hrt_absolute_time();
      r.force[0] = 0.7f;  // a bias to null
      raw_pub.publish(r);
      advance(2_ms);
    }
  };
  auto wrench = [&] {
    ft_sensor_wrench_s w{};
    wrench_sub.copy(&w);
    return w;
  };
  feed(0.1);
  EXPECT_FALSE(wrench().tared);
  ft_sensor_command_s c{};
  c.timestamp = hrt_absolute_time();
  c.command_id = 5;
  c.command = ft_sensor_command_s::COMMAND_TARE;
  command_pub.publish(c);
  feed(0.02);
  EXPECT_EQ(wrench().tare_command_id, 5u);
  EXPECT_EQ(wrench().tare_state, ft_sensor_wrench_s::TARE_COLLECTING);
  feed(1.0);
  EXPECT_EQ(wrench().tare_state, ft_sensor_wrench_s::TARE_DONE);
  EXPECT_TRUE(wrench().tared);
  // Moving: the next tare is refused, with its own id.
  joint_speed = 0.5;
  c.command_id = 6;
  c.timestamp = hrt_absolute_time();
  command_pub.publish(c);
  feed(0.05);
  EXPECT_EQ(wrench().tare_command_id, 6u);
  EXPECT_EQ(wrench().tare_state, ft_sensor_wrench_s::TARE_REFUSED_MOVING);
}

// ---- Plan upload (sortie_plan_chunk -> sortie_plan_status; DO_NDT SORTIE_START / SORTIE_ABORT)

namespace {

std::string readFile(const std::string &path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class PlanUploadTest : public NdtMissionModuleTest {
 protected:
  void SetUp() override {
    NdtMissionModuleTest::SetUp();
    plan_status_sub_ = std::make_unique<uORB::Subscription>(ORB_ID(sortie_plan_status));
  }
  void TearDown() override {
    plan_status_sub_.reset();
    NdtMissionModuleTest::TearDown();
  }
  // The pieces of `text` (as dds_plan_upload cuts them), published in `order` (default: in order).
  void upload(const std::string &text, uint32_t id, std::vector<size_t> order = {}) {
    constexpr size_t n = sortie_plan_chunk_s::DATA_SIZE;
    const size_t count = (text.size() + n - 1) / n;
    if (order.empty()) {
      for (size_t i = 0; i < count; ++i) order.push_back(i);
    }
    for (size_t i : order) {
      sortie_plan_chunk_s c{};
      c.timestamp = hrt_absolute_time();
      c.upload_id = id;
      c.chunk_index = static_cast<uint16_t>(i);
      c.chunk_count = static_cast<uint16_t>(count);
      c.total_size = static_cast<uint32_t>(text.size());
      c.crc32 = sortie::planCrc32(text);
      c.length = static_cast<uint16_t>(std::min(n, text.size() - i * n));
      std::memcpy(c.data, text.data() + i * n, c.length);
      chunk_pub_.publish(c);
      step();  // a piece per 10 ms step (the tool's 50 Hz is slower)
      collect();
    }
  }
  void collect() {
    sortie_plan_status_s s;
    while (plan_status_sub_->update(&s)) plan_statuses_.push_back(s);
  }
  // Steps until a status of `id` other than RECEIVING arrives.
  std::optional<sortie_plan_status_s> decision(uint32_t id, double seconds = 2.0) {
    std::optional<sortie_plan_status_s> found;
    runUntil([&] {
      collect();
      for (const auto &s : plan_statuses_) {
        if (s.upload_id == id && s.state != sortie_plan_status_s::STATE_RECEIVING) found = s;
      }
      return found.has_value();
    }, seconds);
    return found;
  }
  void sortieCommand(float action, float id) {
    vehicle_command_s c{};
    c.timestamp = hrt_absolute_time();
    c.command = vehicle_command_s::VEHICLE_CMD_DO_NDT;
    c.param1 = action;
    c.param2 = id;
    c.source_system = 255;
    c.source_component = 191;
    c.from_external = true;
    command_pub_.publish(c);
  }
  std::optional<vehicle_command_ack_s> ackFor(uint16_t component = 191) {
    runUntil([&] { return !acks_.empty(); }, 0.5);
    for (const auto &a : acks_) {
      if (a.target_component == component) return a;
    }
    return std::nullopt;
  }
  static std::string error(const sortie_plan_status_s &s) { return std::string(s.error); }

  const std::string plan_ = readFile(std::string(OMNINDT_ROMFS) + "/sortie/two_walls.plan.yaml");
  uORB::Publication<sortie_plan_chunk_s> chunk_pub_{ORB_ID(sortie_plan_chunk)};
  uORB::Publication<vehicle_command_s> command_pub_{ORB_ID(vehicle_command)};
  std::unique_ptr<uORB::Subscription> plan_status_sub_;
  std::vector<sortie_plan_status_s> plan_statuses_;
};

}  // namespace

TEST_F(PlanUploadTest, TheBundledPlanIsAcceptedThenFlownByCommandAndANewUploadWaits) {
  rig_->flying = false;  // on the ground, where a sortie starts
  startMission();
  runUntil([] { return false; }, 0.3);
  ASSERT_GT(plan_.size(), 2 * sortie_plan_chunk_s::DATA_SIZE);
  // Out of order, the second piece twice.
  std::vector<size_t> order;
  const size_t count = (plan_.size() + sortie_plan_chunk_s::DATA_SIZE - 1) / sortie_plan_chunk_s::DATA_SIZE;
  for (size_t i = count; i-- > 0;) order.push_back(i);
  order.insert(order.begin() + 2, 1);
  upload(plan_, 77, order);
  const auto accepted = decision(77);
  ASSERT_TRUE(accepted);
  EXPECT_EQ(accepted->state, sortie_plan_status_s::STATE_ACCEPTED) << error(*accepted);
  EXPECT_EQ(accepted->point_count, 10);
  EXPECT_STREQ(accepted->name, "mock-up corner, two walls");
  EXPECT_EQ(accepted->chunks_received, count);
  EXPECT_EQ(accepted->first_missing, count);
  bool receiving = false;
  for (const auto &s : plan_statuses_) receiving |= s.upload_id == 77 && s.state == sortie_plan_status_s::STATE_RECEIVING;
  EXPECT_TRUE(receiving) << "progress while the pieces arrive";
  EXPECT_EQ(status_.point_count, 0) << "accepted is not started";

  // Another upload id than the accepted one: refused, nothing flies.
  sortieCommand(sortie_plan_status_s::NDT_ACTION_SORTIE_START, 78.f);
  auto ack = ackFor();
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->result, vehicle_command_ack_s::VEHICLE_CMD_RESULT_DENIED);
  EXPECT_EQ(ack->result_param2, sortie_plan_status_s::REFUSAL_NOT_ACCEPTED);
  EXPECT_EQ(mission_->sortie().phase(), sortie::SortiePhase::Idle);

  acks_.clear();
  sortieCommand(sortie_plan_status_s::NDT_ACTION_SORTIE_START, 77.f);
  ack = ackFor();
  ASSERT_TRUE(ack);
  collect();
  EXPECT_EQ(ack->result, vehicle_command_ack_s::VEHICLE_CMD_RESULT_ACCEPTED) << error(plan_statuses_.back());
  ASSERT_TRUE(runUntil([&] { return status_.point_count == 10; }, 1.0));
  EXPECT_EQ(status_.sortie_phase, ndt_mission_status_s::SORTIE_TAKEOFF);
  EXPECT_TRUE(mission_->sortie().active());
  EXPECT_EQ(mission_->sortie().plan().source, "upload 77");
  collect();
  EXPECT_EQ(plan_statuses_.back().state, sortie_plan_status_s::STATE_STARTED);
  EXPECT_EQ(plan_statuses_.back().point_count, 10);

  // While it flies, a new plan is refused with the reason, and a second start too.
  upload(plan_, 79);
  const auto busy = decision(79);
  ASSERT_TRUE(busy);
  EXPECT_EQ(busy->state, sortie_plan_status_s::STATE_REFUSED);
  EXPECT_EQ(busy->refusal, sortie_plan_status_s::REFUSAL_BUSY);
  EXPECT_NE(error(*busy).find("a sortie is flying (takeoff)"), std::string::npos) << error(*busy);
  EXPECT_EQ(mission_->sortie().plan().source, "upload 77") << "the flying plan is not replaced";
  acks_.clear();
  sortieCommand(sortie_plan_status_s::NDT_ACTION_SORTIE_START, NAN);
  ack = ackFor();
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->result_param2, sortie_plan_status_s::REFUSAL_BUSY);

  // The companion ends it: home and land, as `ndt_mission sortie abort`.
  acks_.clear();
  sortieCommand(sortie_plan_status_s::NDT_ACTION_SORTIE_ABORT, NAN);
  ack = ackFor();
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->result, vehicle_command_ack_s::VEHICLE_CMD_RESULT_ACCEPTED);
  runUntil([] { return false; }, 0.1);
  EXPECT_EQ(mission_->sortie().log().end_reason, "aborted");
}

TEST_F(PlanUploadTest, AMalformedPlanIsRefusedNamingItsLine) {
  startMission();
  // An unknown key on line 5 of the text.
  std::string text = plan_;
  size_t at = 0;
  for (int line = 1; line < 5; ++line) at = text.find('\n', at) + 1;
  text.insert(at, "colour: blue\n");
  upload(text, 5);
  const auto refused = decision(5);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->state, sortie_plan_status_s::STATE_REFUSED);
  EXPECT_EQ(refused->refusal, sortie_plan_status_s::REFUSAL_INVALID);
  EXPECT_EQ(error(*refused).rfind("upload 5:5:", 0), 0u) << error(*refused);
  EXPECT_NE(error(*refused).find("colour"), std::string::npos) << error(*refused);
  std::ostringstream status;
  mission_->print_status(status);
  EXPECT_NE(status.str().find("plan upload 5: refused, 16/16 chunks, 0 points: upload 5:5:"), std::string::npos)
      << status.str();
  // Refused plans are not kept: a start has nothing to fly.
  sortieCommand(sortie_plan_status_s::NDT_ACTION_SORTIE_START, NAN);
  const auto ack = ackFor();
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->result_param2, sortie_plan_status_s::REFUSAL_NOT_ACCEPTED);
}

TEST_F(PlanUploadTest, AForceTheArmCannotGiveIsRefusedAsFromTheShell) {
  startMission();
  set_param("ARM_FD", 3.0);  // the plan asks 3.5 N by default
  runUntil([] { return false; }, 0.2);
  upload(plan_, 6);
  const auto refused = decision(6);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->refusal, sortie_plan_status_s::REFUSAL_INVALID);
  EXPECT_NE(error(*refused).find("above ARM_FD"), std::string::npos) << error(*refused);
}

TEST_F(PlanUploadTest, MissingPiecesTimeOutAndACorruptTextFailsItsCrc) {
  startMission();
  upload(plan_, 8, {0, 1, 3});  // piece 2 never comes
  const auto late = decision(8, 10.0);
  ASSERT_TRUE(late);
  EXPECT_EQ(late->refusal, sortie_plan_status_s::REFUSAL_TIMEOUT);
  EXPECT_EQ(late->first_missing, 2);
  EXPECT_NE(error(*late).find("first 2"), std::string::npos) << error(*late);
  // A piece whose bytes differ from what the CRC covers.
  constexpr size_t n = sortie_plan_chunk_s::DATA_SIZE;
  const size_t count = (plan_.size() + n - 1) / n;
  for (size_t i = 0; i < count; ++i) {
    sortie_plan_chunk_s c{};
    c.upload_id = 9;
    c.chunk_index = static_cast<uint16_t>(i);
    c.chunk_count = static_cast<uint16_t>(count);
    c.total_size = static_cast<uint32_t>(plan_.size());
    c.crc32 = sortie::planCrc32(plan_);
    c.length = static_cast<uint16_t>(std::min(n, plan_.size() - i * n));
    std::memcpy(c.data, plan_.data() + i * n, c.length);
    if (i == 1) c.data[7] ^= 1;
    chunk_pub_.publish(c);
    step();
  }
  const auto crc = decision(9);
  ASSERT_TRUE(crc);
  EXPECT_EQ(crc->refusal, sortie_plan_status_s::REFUSAL_CRC);
}

TEST_F(PlanUploadTest, AStartInTheAirIsRefusedWithTheSortiesReason) {
  startMission();  // the rig hovers: a sortie starts on the ground only
  upload(plan_, 12);
  ASSERT_TRUE(decision(12));
  sortieCommand(sortie_plan_status_s::NDT_ACTION_SORTIE_START, NAN);
  const auto ack = ackFor();
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->result, vehicle_command_ack_s::VEHICLE_CMD_RESULT_DENIED);
  EXPECT_EQ(ack->result_param2, sortie_plan_status_s::REFUSAL_START_FAILED);
  runUntil([] { return false; }, 0.05);
  collect();
  EXPECT_EQ(plan_statuses_.back().state, sortie_plan_status_s::STATE_ACCEPTED) << "still there for a later start";
  EXPECT_NE(error(plan_statuses_.back()).find("not on the ground"), std::string::npos) << error(plan_statuses_.back());
  EXPECT_EQ(mission_->sortie().phase(), sortie::SortiePhase::Idle);
}
