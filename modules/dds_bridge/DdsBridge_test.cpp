// dds_bridge on the real bus in lockstep, a companion as a DDS participant in the same process
// (lib/dds, as ndt_monitor uses it). Runs in its own network namespace; one domain per test.
#include "DdsBridge.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <thread>

#include "support/FunctionalTest.hpp"
#include "uorb/Publication.hpp"
#include "uorb/topics/ndt_mission_status.hpp"
#include "uorb/topics/offboard_control_mode.hpp"
#include "uorb/topics/offboard_trajectory_setpoint.hpp"
#include "uorb/topics/thickness_measurement.hpp"
#include "uorb/topics/vehicle_command.hpp"
#include "uorb/topics/vehicle_status.hpp"

namespace omnindt {
namespace {

using namespace time_literals;
using namespace std::chrono_literals;
using dds::Reject;

dds::CdrCodec codec(const char *uorb, const char *wire) {
  auto c = dds::CdrCodec::create(*dds::find_uorb_message(uorb), wire ? dds::find_message(wire) : nullptr,
                                 std::strcmp(uorb, "vehicle_status") == 0
                                     ? dds::MappingOptions{{"failure_detector_status"}, {}}
                                     : dds::MappingOptions{});
  EXPECT_TRUE(c.ok()) << c.error();
  return std::move(c.value());
}

// Collects what a reader receives, from Fast DDS's threads.
template <class T>
struct Inbox {
  std::mutex m;
  std::vector<T> samples;
  dds::ReaderCallback callback() {
    return [this](const void *s, const dds::SampleMeta &) {
      std::lock_guard l(m);
      samples.push_back(*static_cast<const T *>(s));
    };
  }
  size_t size() {
    std::lock_guard l(m);
    return samples.size();
  }
  T last() {
    std::lock_guard l(m);
    return samples.back();
  }
};

class DdsBridgeTest : public test::FunctionalTest {
 protected:
  void TearDown() override {
    bridge_.reset();
    companion_.reset();
    FunctionalTest::TearDown();
  }
  void start(int domain, const platform::Args &extra = {}) {
    platform::Args args{"dds_bridge", "start", "-d", std::to_string(domain)};
    args.insert(args.end(), extra.begin(), extra.end());
    std::string error;
    bridge_ = DdsBridge::create(shell_, args, error);
    ASSERT_NE(bridge_, nullptr) << error;
    dds::ParticipantConfig cfg;
    cfg.domain_id = domain;
    cfg.name = "companion";
    auto p = dds::DdsParticipant::create(cfg);
    ASSERT_TRUE(p.ok()) << p.error();
    companion_ = std::move(p.value());
  }
  // Lets virtual time pass in small steps while DDS delivers in wall time, until `done`.
  template <class Pred>
  bool pump(Pred done, std::chrono::milliseconds wall = 5000ms, hrt_abstime step = 5_ms) {
    const auto end = std::chrono::steady_clock::now() + wall;
    while (std::chrono::steady_clock::now() < end) {
      advance(step);
      if (done()) return true;
      std::this_thread::sleep_for(1ms);
    }
    return done();
  }
  template <class T>
  std::unique_ptr<dds::DdsWriter> writer(const std::string &topic, const dds::CdrCodec &c) {
    auto w = companion_->create_writer(topic, c, dds::QosSpec{true, false, 64});
    EXPECT_TRUE(w.ok()) << w.error();
    return std::move(w.value());
  }
  dds_bridge_status_s status() {
    dds_bridge_status_s s{};
    uORB::Subscription sub{ORB_ID(dds_bridge_status)};
    sub.copy(&s);
    return s;
  }

  std::ostringstream out_;
  platform::Shell shell_{out_};
  std::unique_ptr<DdsBridge> bridge_;
  std::unique_ptr<dds::DdsParticipant> companion_;
};

TEST_F(DdsBridgeTest, VehicleStatusReachesALateCompanionAsPx4MsgsWithOurSystemId) {
  set_param("DDS_SYS_ID", 7);
  start(171);
  uORB::Publication<vehicle_status_s> pub{ORB_ID(vehicle_status)};
  vehicle_status_s vs{};
  vs.timestamp = hrt_absolute_time();
  vs.arming_state = vehicle_status_s::ARMING_STATE_ARMED;
  vs.nav_state = vehicle_status_s::NAVIGATION_STATE_OFFBOARD;
  vs.pre_flight_checks_pass = true;
  pub.publish(vs);
  advance(20_ms);  // sent before anyone listens
  const dds::CdrCodec c = codec("vehicle_status", "px4_msgs/msg/VehicleStatus");
  Inbox<vehicle_status_s> inbox;
  auto reader = companion_->create_reader("rt/fmu/out/vehicle_status", c, dds::QosSpec{true, true, 1}, inbox.callback());
  ASSERT_TRUE(reader.ok());
  ASSERT_TRUE(pump([&] { return inbox.size() >= 1; })) << "transient local: the late joiner gets the latest";
  EXPECT_EQ(inbox.last().nav_state, vehicle_status_s::NAVIGATION_STATE_OFFBOARD);
  EXPECT_TRUE(inbox.last().pre_flight_checks_pass);
  // The bridge's wire bytes carry DDS_SYS_ID as system_id (fill: param DDS_SYS_ID).
  auto expected = dds::CdrCodec::create(
      *dds::find_uorb_message("vehicle_status"), dds::find_message("px4_msgs/msg/VehicleStatus"),
      dds::MappingOptions{{"failure_detector_status"},
                          {{"vehicle_type", 1}, {"system_type", 14}, {"system_id", 7}, {"component_id", 1}}});
  ASSERT_TRUE(expected.ok());
  const dds::CdrCodec *used = bridge_->outbound_codec("vehicle_status");
  ASSERT_NE(used, nullptr);
  std::vector<uint8_t> a(used->serialized_size()), b(expected.value().serialized_size());
  used->serialize(&vs, a.data(), static_cast<uint32_t>(a.size()));
  expected.value().serialize(&vs, b.data(), static_cast<uint32_t>(b.size()));
  EXPECT_EQ(a, b);
}

TEST_F(DdsBridgeTest, NamespacesComeFromTheParameterOrTheStartOption) {
  set_param("DDS_NS_IDX", 3);
  start(172);
  EXPECT_EQ(bridge_->ns(), "uav_3");
  uORB::Publication<ndt_mission_status_s> pub{ORB_ID(ndt_mission_status)};
  ndt_mission_status_s s{};
  s.phase = ndt_mission_status_s::PHASE_MEASURE;
  s.point_id = 12;
  const dds::CdrCodec c = codec("ndt_mission_status", nullptr);
  Inbox<ndt_mission_status_s> inbox;
  auto reader = companion_->create_reader("rt/uav_3/fmu/out/ndt_mission_status", c, dds::QosSpec{true, true, 1},
                                          inbox.callback());
  ASSERT_TRUE(reader.ok());
  ASSERT_TRUE(pump([&] {
    s.timestamp = hrt_absolute_time();
    pub.publish(s);
    return inbox.size() >= 1;
  }));
  EXPECT_EQ(inbox.last().point_id, 12u);
  bridge_.reset();
  std::string error;
  bridge_ = DdsBridge::create(shell_, {"dds_bridge", "start", "-d", "172", "-n", "/fleet/b"}, error);
  ASSERT_NE(bridge_, nullptr) << error;
  EXPECT_EQ(bridge_->ns(), "fleet/b");
  bridge_.reset();
  EXPECT_EQ(DdsBridge::create(shell_, {"dds_bridge", "start", "-n", "9bad"}, error), nullptr);
  EXPECT_NE(error.find("9bad"), std::string::npos) << error;
}

TEST_F(DdsBridgeTest, EveryMeasurementOfAQueuedTopicGoesOut) {
  start(173);
  const dds::CdrCodec c = codec("thickness_measurement", nullptr);
  Inbox<thickness_measurement_s> inbox;
  auto reader = companion_->create_reader("rt/fmu/out/thickness_measurement", c, dds::QosSpec{true, true, 16},
                                          inbox.callback());
  ASSERT_TRUE(reader.ok());
  ASSERT_TRUE(pump([&] { return reader.value()->matched_writers() == 1; }));
  uORB::Publication<thickness_measurement_s> pub{ORB_ID(thickness_measurement)};
  for (uint32_t i = 1; i <= 4; ++i) {  // a burst within one bridge period: the uORB queue holds 4
    thickness_measurement_s m{};
    m.timestamp = hrt_absolute_time();
    m.point_id = i;
    m.thickness_mean = 5.0f + static_cast<float>(i) * 0.1f;
    pub.publish(m);
  }
  ASSERT_TRUE(pump([&] { return inbox.size() >= 4; }));
  for (uint32_t i = 0; i < 4; ++i) EXPECT_EQ(inbox.samples[i].point_id, i + 1);
}

TEST_F(DdsBridgeTest, AnInboundCommandReachesTheBusMarkedExternal) {
  start(174);
  uORB::Subscription sub{ORB_ID(vehicle_command)};
  const dds::CdrCodec c = codec("vehicle_command", "px4_msgs/msg/VehicleCommand");
  auto w = writer<vehicle_command_s>("rt/fmu/in/vehicle_command", c);
  ASSERT_TRUE(pump([&] { return w->matched_readers() == 1; }));
  vehicle_command_s cmd{};
  cmd.command = vehicle_command_s::VEHICLE_CMD_DO_NDT;
  cmd.param1 = vehicle_command_s::NDT_ACTION_START;
  cmd.param2 = 3;
  cmd.param7 = NAN;
  cmd.target_system = 1;
  ASSERT_TRUE(w->write(&cmd));
  vehicle_command_s got{};
  ASSERT_TRUE(pump([&] { return sub.update(&got); }));
  EXPECT_EQ(got.command, vehicle_command_s::VEHICLE_CMD_DO_NDT);
  EXPECT_EQ(got.param2, 3.f);
  EXPECT_TRUE(got.from_external);
  EXPECT_GT(got.timestamp, 0u) << "unstamped: stamped on arrival";
  EXPECT_EQ(bridge_->accepted(), 1u);
}

TEST_F(DdsBridgeTest, InvalidInboundSamplesAreRefusedCountedAndReported) {
  start(175);
  uORB::Subscription sub{ORB_ID(vehicle_command)};
  uORB::Subscription sp_sub{ORB_ID(offboard_trajectory_setpoint)};
  const dds::CdrCodec cc = codec("vehicle_command", "px4_msgs/msg/VehicleCommand");
  const dds::CdrCodec sc = codec("offboard_trajectory_setpoint", "px4_msgs/msg/TrajectorySetpoint");
  auto cmd_w = writer<vehicle_command_s>("rt/fmu/in/vehicle_command", cc);
  auto sp_w = writer<offboard_trajectory_setpoint_s>("rt/fmu/in/trajectory_setpoint", sc);
  ASSERT_TRUE(pump([&] { return cmd_w->matched_readers() == 1 && sp_w->matched_readers() == 1; }));
  vehicle_command_s other{};
  other.command = vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM;
  other.param1 = 1;
  other.target_system = 9;  // another vehicle
  cmd_w->write(&other);
  vehicle_command_s reboot{};
  reboot.command = 246;
  cmd_w->write(&reboot);
  vehicle_command_s stamped{};  // stamped with a companion clock, but no time sync ran
  stamped.command = vehicle_command_s::VEHICLE_CMD_NAV_LAND;
  stamped.timestamp = 1'700'000'000'000'000ULL;
  cmd_w->write(&stamped);
  offboard_trajectory_setpoint_s sp{};
  for (float *v : {sp.position, sp.velocity, sp.acceleration, sp.jerk}) {
    for (int i = 0; i < 3; ++i) v[i] = NAN;
  }
  sp.position[0] = INFINITY;
  sp_w->write(&sp);  // no offboard_control_mode yet, and Inf
  ASSERT_TRUE(pump([&] { return bridge_->rejected(Reject::NoControlMode) == 1 && bridge_->rejected(Reject::NoTimesync) == 1; }));
  EXPECT_EQ(bridge_->rejected(Reject::WrongTarget), 1u);
  EXPECT_EQ(bridge_->rejected(Reject::Unsupported), 1u);
  EXPECT_EQ(bridge_->accepted(), 0u);
  vehicle_command_s nothing;
  EXPECT_FALSE(sub.update(&nothing)) << "nothing refused reaches the bus";
  offboard_trajectory_setpoint_s nothing_sp;
  EXPECT_FALSE(sp_sub.update(&nothing_sp));
  advance(1200_ms);  // the next 1 Hz status (on the first tick after a second)
  const dds_bridge_status_s s = status();
  EXPECT_EQ(s.samples_rejected, 4u);
  EXPECT_EQ(s.rejects[dds_bridge_status_s::REJECT_WRONG_TARGET], 1u);
  EXPECT_EQ(s.rejects[dds_bridge_status_s::REJECT_NO_TIMESYNC], 1u);
  EXPECT_EQ(s.state, dds_bridge_status_s::STATE_RUNNING);
  std::ostringstream text;
  bridge_->print_status(text);
  EXPECT_NE(text.str().find("wrong_target"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("rt/fmu/in/vehicle_command"), std::string::npos);
}

TEST_F(DdsBridgeTest, AFloodIsCutByTheQueueAndTheRateLimit) {
  start(176);
  const dds::CdrCodec cc = codec("vehicle_command", "px4_msgs/msg/VehicleCommand");
  auto w = writer<vehicle_command_s>("rt/fmu/in/vehicle_command", cc);
  ASSERT_TRUE(pump([&] { return w->matched_readers() == 1; }));
  vehicle_command_s land{};
  land.command = vehicle_command_s::VEHICLE_CMD_NAV_LAND;
  for (int i = 0; i < 50; ++i) w->write(&land);  // while the bridge does not run
  std::this_thread::sleep_for(300ms);              // (wall time: let them all arrive)
  advance(5_ms);
  EXPECT_EQ(bridge_->rejected(Reject::QueueFull), 50u - 32u);
  EXPECT_EQ(bridge_->accepted(), 4u) << "20 Hz, bursts of 4";
  EXPECT_EQ(bridge_->rejected(Reject::Rate), 28u);
}

TEST_F(DdsBridgeTest, TimeSyncConvergesAndConvertsStampedSamples) {
  start(177);
  constexpr int64_t kOffset = 5'000'000'000;  // the companion's clock is 5000 s ahead
  auto companion_now = [] { return hrt_absolute_time() + static_cast<uint64_t>(kOffset); };
  const dds::CdrCodec tc = codec("timesync", nullptr);
  Inbox<timesync_s> replies;
  auto reader = companion_->create_reader("rt/fmu/out/timesync_reply", tc, dds::QosSpec{true, true, 4}, replies.callback());
  auto req = writer<timesync_s>("rt/fmu/in/timesync_request", tc);
  ASSERT_TRUE(pump([&] { return req->matched_readers() == 1 && reader.value()->matched_writers() == 1; }));
  timesync_s last{};
  uint64_t last_receive = 0;
  for (uint32_t seq = 1; seq <= 8; ++seq) {
    timesync_s r{};
    r.client_id = 42;
    r.seq = seq;
    r.client_send = companion_now();
    r.previous_seq = last.seq;
    r.previous_client_receive = last_receive;
    req->write(&r);
    // 1 ms of lockstep time per (>= 1 ms) wall step: the round trip crosses DDS in wall time, and
    // at 5 ms per step a reply that took 4 steps (a loaded machine, an ASan build) already looked
    // like 20 ms, the largest round trip the time sync accepts.
    ASSERT_TRUE(pump([&] { return replies.size() >= seq; }, 5000ms, 1_ms)) << seq;
    last = replies.last();
    last_receive = companion_now();
    EXPECT_EQ(last.seq, seq);
    EXPECT_EQ(last.client_send, r.client_send);
    EXPECT_GE(last.server_send, last.server_receive);
  }
  advance(1200_ms);  // the next 1 Hz status (on the first tick after a second)
  const dds_bridge_status_s s = status();
  EXPECT_TRUE(s.timesync_converged);
  EXPECT_LE(std::llabs(s.timesync_offset_us - kOffset), 20'000) << s.timesync_offset_us;
  uORB::Subscription ts{ORB_ID(timesync_status)};
  timesync_status_s tss{};
  ASSERT_TRUE(ts.copy(&tss));
  EXPECT_EQ(tss.source_protocol, timesync_status_s::SOURCE_PROTOCOL_DDS);
  EXPECT_EQ(tss.estimated_offset, s.timesync_offset_us);
  // A stamped command now converts to vehicle time.
  uORB::Subscription sub{ORB_ID(vehicle_command)};
  const dds::CdrCodec cc = codec("vehicle_command", "px4_msgs/msg/VehicleCommand");
  auto w = writer<vehicle_command_s>("rt/fmu/in/vehicle_command", cc);
  ASSERT_TRUE(pump([&] { return w->matched_readers() == 1; }));
  vehicle_command_s cmd{};
  cmd.command = vehicle_command_s::VEHICLE_CMD_NAV_LAND;
  const uint64_t vehicle_stamp = hrt_absolute_time();
  cmd.timestamp = vehicle_stamp + static_cast<uint64_t>(kOffset);
  w->write(&cmd);
  vehicle_command_s got{};
  ASSERT_TRUE(pump([&] { return sub.update(&got); }));
  EXPECT_LE(std::llabs(static_cast<long long>(got.timestamp) - static_cast<long long>(vehicle_stamp)), 20'000);
}

TEST_F(DdsBridgeTest, TheNetworkProfileReallyApplies) {
  set_param("DDS_NET_PROF", 1);
  start(178);
  std::vector<dds::RemoteParticipant> seen;
  ASSERT_TRUE(pump([&] {
    seen = companion_->remote_participants();
    return !seen.empty();
  }, 10000ms));
  EXPECT_EQ(seen.front().name, "omnindt_vehicle") << "the name from ROMFS/dds/network_profile.xml";
}

TEST_F(DdsBridgeTest, StartRefusesABadTopicTable) {
  const std::string path = ::testing::TempDir() + "/bad_dds_topics.yaml";
  std::ofstream(path) << "publications:\n  - topic: vehicle_status\n    type: px4_msgs/msg/VehicleStatus\n";
  std::string error;
  EXPECT_EQ(DdsBridge::create(shell_, {"dds_bridge", "start", "-d", "179", "-t", path}, error), nullptr);
  EXPECT_NE(error.find("failure_detector_status"), std::string::npos) << error;
  EXPECT_EQ(DdsBridge::create(shell_, {"dds_bridge", "start", "-d", "300"}, error), nullptr);
  EXPECT_EQ(DdsBridge::create(shell_, {"dds_bridge", "start", "-q"}, error), nullptr);
}

}  // namespace
}  // namespace omnindt
