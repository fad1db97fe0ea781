// Inbound rules one by one: each refusal with its reason, each accepted sample as converted.
#include "dds/InboundChecks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dds/TimeSync.hpp"

namespace omnindt::dds {
namespace {

constexpr uint64_t kNow = 100'000'000;         // vehicle clock at arrival (100 s)
constexpr int64_t kOffset = 1'700'000'000'000; // companion clock minus vehicle clock (wall-clock stamps)

InboundClock synced() { return InboundClock{kNow, true, kOffset}; }
uint64_t companion(uint64_t vehicle_us) { return vehicle_us + static_cast<uint64_t>(kOffset); }

vehicle_odometry_s good_odometry() {
  vehicle_odometry_s m{};
  m.timestamp_sample = companion(kNow - 30'000);
  m.pose_frame = vehicle_odometry_s::POSE_FRAME_NED;
  m.position[0] = 1.f;
  m.position[1] = 2.f;
  m.position[2] = -1.5f;
  m.q[0] = 1.f;
  m.velocity_frame = vehicle_odometry_s::VELOCITY_FRAME_NED;
  for (float *v : {m.angular_velocity, m.position_variance, m.orientation_variance, m.velocity_variance}) {
    for (int i = 0; i < 3; ++i) v[i] = NAN;
  }
  m.position_variance[0] = 0.01f;
  return m;
}

TEST(InboundTime, ConvertsWithTheOffsetAndRefusesWhatItCannotInterpret) {
  InboundLimits l;
  uint64_t t = companion(kNow - 10'000);
  EXPECT_FALSE(to_vehicle_time(t, synced(), l, true));
  EXPECT_EQ(t, kNow - 10'000);
  t = companion(kNow - 10'000);
  EXPECT_EQ(to_vehicle_time(t, InboundClock{kNow, false, 0}, l, true), Reject::NoTimesync);
  t = companion(kNow - l.stale_us - 1);
  EXPECT_EQ(to_vehicle_time(t, synced(), l, true), Reject::Stale);
  t = companion(kNow + l.future_us + 1);
  EXPECT_EQ(to_vehicle_time(t, synced(), l, true), Reject::Future);
  t = 5;  // a companion stamp from before the vehicle booted
  EXPECT_EQ(to_vehicle_time(t, synced(), l, true), Reject::Stale);
  t = 0;
  EXPECT_EQ(to_vehicle_time(t, synced(), l, true), Reject::Unstamped);
  t = 0;
  EXPECT_FALSE(to_vehicle_time(t, InboundClock{kNow, false, 0}, l, false)) << "unstamped is fine where allowed";
  EXPECT_EQ(t, kNow);
}

// Found by the dds_inbound fuzzer: a stamp beyond 2^63 made the signed conversion overflow (UB;
// UBSan stops there) and, as it wrapped, read as a time before boot. Any 64-bit stamp and offset
// now gives a defined answer: ahead of the vehicle is Future, before its clock began is Stale.
TEST(InboundTime, AnySixtyFourBitStampAndOffsetGivesADefinedAnswer) {
  InboundLimits l;
  uint64_t t = UINT64_MAX;
  EXPECT_EQ(to_vehicle_time(t, InboundClock{kNow, true, 50}, l, true), Reject::Future);
  t = 0x8000'0000'0000'0000ULL + 5;
  EXPECT_EQ(to_vehicle_time(t, InboundClock{kNow, true, 414'195'908'773}, l, true), Reject::Future);
  t = UINT64_MAX - 10;
  EXPECT_EQ(to_vehicle_time(t, InboundClock{kNow, true, -1'000'000}, l, true), Reject::Future) << "carry out of 64 bits";
  t = 100;
  EXPECT_EQ(to_vehicle_time(t, InboundClock{kNow, true, INT64_MAX}, l, true), Reject::Stale);
  t = kNow;
  EXPECT_EQ(to_vehicle_time(t, InboundClock{kNow, true, INT64_MIN}, l, true), Reject::Future);
  t = kNow - 1000 + 0x4000'0000'0000'0000ULL;  // a huge but exact offset still converts
  EXPECT_FALSE(to_vehicle_time(t, InboundClock{kNow, true, 0x4000'0000'0000'0000LL}, l, true));
  EXPECT_EQ(t, kNow - 1000);
}

TEST(InboundVisualOdometry, AcceptsAGoodSampleAndConvertsItsSampleTime) {
  InboundChecker c;
  auto m = good_odometry();
  EXPECT_FALSE(c.visual_odometry(m, synced()));
  EXPECT_EQ(m.timestamp_sample, kNow - 30'000);
  EXPECT_EQ(m.timestamp, kNow);
}

TEST(InboundVisualOdometry, RefusesEachBadInputWithItsReason) {
  InboundChecker c;
  struct Case {
    const char *what;
    void (*spoil)(vehicle_odometry_s &);
    Reject expected;
  };
  const Case cases[] = {
      {"Inf position", [](vehicle_odometry_s &m) { m.position[1] = INFINITY; }, Reject::NotFinite},
      {"partial NaN position", [](vehicle_odometry_s &m) { m.position[1] = NAN; }, Reject::NotFinite},
      {"NaN in q", [](vehicle_odometry_s &m) { m.q[2] = NAN; }, Reject::NotFinite},
      {"nothing given",
       [](vehicle_odometry_s &m) {
         for (float &v : m.position) v = NAN;
         for (float &v : m.q) v = NAN;
         for (float &v : m.velocity) v = NAN;
       },
       Reject::NotFinite},
      {"unknown pose frame", [](vehicle_odometry_s &m) { m.pose_frame = 7; }, Reject::Frame},
      {"pose without frame", [](vehicle_odometry_s &m) { m.pose_frame = vehicle_odometry_s::POSE_FRAME_UNKNOWN; }, Reject::Frame},
      {"velocity frame 9", [](vehicle_odometry_s &m) { m.velocity_frame = 9; }, Reject::Frame},
      {"velocity without frame",
       [](vehicle_odometry_s &m) { m.velocity_frame = 0; },
       Reject::Frame},
      {"1 km away", [](vehicle_odometry_s &m) { m.position[0] = 1000.f; }, Reject::Range},
      {"non-unit q", [](vehicle_odometry_s &m) { m.q[0] = 0.5f; }, Reject::Range},
      {"negative variance", [](vehicle_odometry_s &m) { m.position_variance[0] = -1.f; }, Reject::Range},
      {"Inf variance", [](vehicle_odometry_s &m) { m.velocity_variance[0] = INFINITY; }, Reject::NotFinite},
      {"quality 101", [](vehicle_odometry_s &m) { m.quality = 101; }, Reject::Range},
      {"unstamped", [](vehicle_odometry_s &m) { m.timestamp_sample = 0; }, Reject::Unstamped},
      {"stale", [](vehicle_odometry_s &m) { m.timestamp_sample = companion(kNow - 2'000'000); }, Reject::Stale},
  };
  for (const Case &k : cases) {
    auto m = good_odometry();
    if (std::string(k.what) == "velocity without frame") {
      m.velocity[0] = 0.5f;  // a velocity is given, so its frame matters
      m.velocity[1] = 0.f;
      m.velocity[2] = 0.f;
    } else {
      for (float &v : m.velocity) v = NAN;
    }
    k.spoil(m);
    EXPECT_EQ(c.visual_odometry(m, synced()), k.expected) << k.what;
  }
}

offboard_control_mode_s mode(bool pos, bool vel) {
  offboard_control_mode_s m{};
  m.position = pos;
  m.velocity = vel;
  return m;
}

offboard_trajectory_setpoint_s setpoint() {
  offboard_trajectory_setpoint_s s{};
  for (float *v : {s.position, s.velocity, s.acceleration, s.jerk}) {
    for (int i = 0; i < 3; ++i) v[i] = NAN;
  }
  s.position[0] = 1.f;
  s.position[1] = 0.f;
  s.position[2] = -1.5f;
  s.yaw = NAN;
  s.yawspeed = NAN;
  return s;
}

TEST(InboundTrajectorySetpoint, NeedsARecentControlModeAndKeepsOnlyWhatItAllows) {
  InboundChecker c;
  auto s = setpoint();
  EXPECT_EQ(c.trajectory_setpoint(s, synced()), Reject::NoControlMode) << "no heartbeat yet";
  auto m = mode(false, true);
  ASSERT_FALSE(c.offboard_control_mode(m, synced()));
  s = setpoint();
  EXPECT_EQ(c.trajectory_setpoint(s, synced()), Reject::NoControlMode) << "velocity mode, position-only setpoint";
  s = setpoint();
  s.velocity[0] = 0.5f;
  ASSERT_FALSE(c.trajectory_setpoint(s, synced()));
  EXPECT_TRUE(std::isnan(s.position[0])) << "positions cleared: the mode does not control them";
  EXPECT_EQ(s.velocity[0], 0.5f);
  EXPECT_EQ(s.timestamp, kNow) << "unstamped: arrival time";
  m = mode(true, false);
  ASSERT_FALSE(c.offboard_control_mode(m, synced()));
  s = setpoint();
  InboundClock late = synced();
  late.arrival_us += 1'000'001;
  EXPECT_EQ(c.trajectory_setpoint(s, late), Reject::NoControlMode) << "heartbeat older than 1 s";
}

TEST(InboundTrajectorySetpoint, RefusesInfAndOutOfRange) {
  InboundChecker c;
  auto m = mode(true, true);
  ASSERT_FALSE(c.offboard_control_mode(m, synced()));
  auto s = setpoint();
  s.position[2] = -INFINITY;
  EXPECT_EQ(c.trajectory_setpoint(s, synced()), Reject::NotFinite);
  s = setpoint();
  s.jerk[0] = INFINITY;
  EXPECT_EQ(c.trajectory_setpoint(s, synced()), Reject::NotFinite);
  s = setpoint();
  s.position[0] = 150.f;
  EXPECT_EQ(c.trajectory_setpoint(s, synced()), Reject::Range);
  s = setpoint();
  s.velocity[1] = -11.f;
  EXPECT_EQ(c.trajectory_setpoint(s, synced()), Reject::Range);
  s = setpoint();
  s.yawspeed = 10.f;
  EXPECT_EQ(c.trajectory_setpoint(s, synced()), Reject::Range);
  s = setpoint();
  s.timestamp = companion(kNow - 600'000);
  EXPECT_EQ(c.trajectory_setpoint(s, synced()), Reject::Stale);
}

TEST(InboundControlMode, OnlyWhatOmnindtOffboardDoes) {
  InboundChecker c;
  auto m = mode(false, false);
  EXPECT_EQ(c.offboard_control_mode(m, synced()), Reject::Unsupported);
  m = mode(true, false);
  m.attitude = true;
  EXPECT_EQ(c.offboard_control_mode(m, synced()), Reject::Unsupported);
  m = mode(true, false);
  m.direct_actuator = true;
  EXPECT_EQ(c.offboard_control_mode(m, synced()), Reject::Unsupported);
  m = mode(false, false);
  m.acceleration = true;
  EXPECT_FALSE(c.offboard_control_mode(m, synced()));
}

vehicle_command_s command(uint32_t id, float p1) {
  vehicle_command_s c{};
  c.command = id;
  c.param1 = p1;
  c.param7 = NAN;
  c.target_system = 1;
  return c;
}

TEST(InboundVehicleCommand, AcceptsTheCommandsOmnindtTakesFromOutside) {
  InboundChecker c;
  for (auto cmd : {command(vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM, 1.f),
                   command(vehicle_command_s::VEHICLE_CMD_DO_SET_MODE, 1.f),
                   command(vehicle_command_s::VEHICLE_CMD_NAV_TAKEOFF, NAN),
                   command(vehicle_command_s::VEHICLE_CMD_NAV_LAND, 0.f),
                   command(vehicle_command_s::VEHICLE_CMD_DO_NDT, vehicle_command_s::NDT_ACTION_START)}) {
    cmd.param2 = cmd.command == vehicle_command_s::VEHICLE_CMD_DO_SET_MODE ? 6.f : NAN;
    EXPECT_FALSE(c.vehicle_command(cmd, synced())) << cmd.command;
    EXPECT_TRUE(cmd.from_external);
  }
}

TEST(InboundVehicleCommand, RefusesOtherTargetsCommandsAndParameters) {
  InboundChecker c;
  auto cmd = command(vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM, 1.f);
  cmd.target_system = 2;
  EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::WrongTarget);
  cmd.target_system = 0;
  EXPECT_FALSE(c.vehicle_command(cmd, synced())) << "0 is broadcast";
  cmd = command(vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM, 0.5f);
  EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::Range);
  cmd = command(vehicle_command_s::VEHICLE_CMD_PREFLIGHT_CALIBRATION, 1.f);
  EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::Unsupported);
  cmd = command(246, 1.f);  // reboot
  EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::Unsupported);
  cmd = command(vehicle_command_s::VEHICLE_CMD_DO_NDT, 6.f);  // past the sortie's actions
  EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::Range);
  cmd = command(vehicle_command_s::VEHICLE_CMD_DO_NDT, NAN);
  EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::NotFinite);
  cmd = command(vehicle_command_s::VEHICLE_CMD_DO_NDT, 1.f);
  cmd.param2 = 3.5f;
  EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::Range) << "point ids are integers";
  cmd = command(vehicle_command_s::VEHICLE_CMD_NAV_TAKEOFF, 0.f);
  cmd.param7 = 500.f;
  EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::Range);
  cmd = command(vehicle_command_s::VEHICLE_CMD_NAV_LAND, 0.f);
  cmd.param5 = INFINITY;
  EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::NotFinite);
  cmd = command(vehicle_command_s::VEHICLE_CMD_NAV_LAND, 0.f);
  cmd.timestamp = companion(kNow + 1'000'000);
  EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::Future);
}

TEST(InboundVehicleCommand, SortieStartAndAbortTakeAnUploadIdOrNaN) {
  InboundChecker c;
  for (float action : {4.f, 5.f}) {
    auto cmd = command(vehicle_command_s::VEHICLE_CMD_DO_NDT, action);
    cmd.param2 = NAN;
    EXPECT_FALSE(c.vehicle_command(cmd, synced())) << action;
    cmd.param2 = 16777216.f;
    cmd.timestamp = 0;  // (the check stamped it)
    EXPECT_FALSE(c.vehicle_command(cmd, synced())) << action;
    for (float bad : {0.f, -1.f, 2.5f, 16777218.f}) {
      cmd.param2 = bad;
      cmd.timestamp = 0;
      EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::Range) << action << " " << bad;
    }
    cmd.param2 = INFINITY;
    EXPECT_EQ(c.vehicle_command(cmd, synced()), Reject::NotFinite);
  }
}

// A piece as the companion tool sends it: piece `index` of a `total`-byte text.
sortie_plan_chunk_s chunk(uint32_t total, uint16_t index) {
  constexpr uint32_t n = sortie_plan_chunk_s::DATA_SIZE;
  sortie_plan_chunk_s m{};
  m.upload_id = 42;
  m.total_size = total;
  m.chunk_count = static_cast<uint16_t>((total + n - 1) / n);
  m.chunk_index = index;
  m.length = static_cast<uint16_t>(std::min(n, total - index * n));
  m.crc32 = 0x12345678;
  for (uint16_t i = 0; i < m.length; ++i) m.data[i] = 'a';
  return m;
}

TEST(InboundSortiePlanChunk, AcceptsPiecesThatAreWhatTheirHeaderSays) {
  InboundChecker c;
  for (auto m : {chunk(1, 0), chunk(192, 0), chunk(193, 1), chunk(2917, 0), chunk(2917, 15), chunk(65536, 341)}) {
    EXPECT_FALSE(c.sortie_plan_chunk(m, synced())) << m.total_size << " " << m.chunk_index;
    EXPECT_EQ(m.timestamp, kNow) << "unstamped: stamped on arrival";
  }
  auto m = chunk(2917, 3);
  m.timestamp = companion(kNow - 1000);
  EXPECT_FALSE(c.sortie_plan_chunk(m, synced()));
  EXPECT_EQ(m.timestamp, kNow - 1000);
  m = chunk(300, 1);
  m.data[150] = 'x';  // beyond length: cleared, so nothing past the text reaches the bus
  EXPECT_FALSE(c.sortie_plan_chunk(m, synced()));
  EXPECT_EQ(m.data[150], 0);
  EXPECT_EQ(m.data[107], 'a');
}

TEST(InboundSortiePlanChunk, RefusesPiecesThatContradictTheirHeader) {
  InboundChecker c;
  auto m = chunk(500, 0);
  m.upload_id = 0;
  EXPECT_EQ(c.sortie_plan_chunk(m, synced()), Reject::Range);
  m = chunk(500, 0);
  m.total_size = 0;
  EXPECT_EQ(c.sortie_plan_chunk(m, synced()), Reject::Range);
  m = chunk(500, 0);
  m.total_size = sortie_plan_chunk_s::MAX_TOTAL_SIZE + 1;
  EXPECT_EQ(c.sortie_plan_chunk(m, synced()), Reject::Range);
  m = chunk(500, 0);
  m.chunk_count = 4;  // 500 bytes are 3 pieces
  EXPECT_EQ(c.sortie_plan_chunk(m, synced()), Reject::Malformed);
  m = chunk(500, 2);
  m.chunk_index = 3;
  EXPECT_EQ(c.sortie_plan_chunk(m, synced()), Reject::Malformed);
  m = chunk(500, 1);
  m.length = 100;  // a middle piece carries DATA_SIZE bytes
  EXPECT_EQ(c.sortie_plan_chunk(m, synced()), Reject::Malformed);
  m = chunk(500, 2);
  m.length = 192;  // the last one the rest (116)
  EXPECT_EQ(c.sortie_plan_chunk(m, synced()), Reject::Malformed);
  m = chunk(500, 2);
  m.length = 60000;
  EXPECT_EQ(c.sortie_plan_chunk(m, synced()), Reject::Malformed);
  m = chunk(500, 0);
  m.timestamp = companion(kNow - 10'000'000);
  EXPECT_EQ(c.sortie_plan_chunk(m, synced()), Reject::Stale);
  m = chunk(500, 0);
  m.timestamp = 12345;
  EXPECT_EQ(c.sortie_plan_chunk(m, InboundClock{kNow, false, 0}), Reject::NoTimesync);
  // Through the dispatch the bridge uses.
  m = chunk(500, 1);
  m.length = 1;
  EXPECT_EQ(c.check(InboundCheck::SortiePlanChunk, &m, synced()), Reject::Malformed);
}

TEST(InboundChecks, CheckNamesRoundTripAndNameTheirMessage) {
  for (InboundCheck k : {InboundCheck::VisualOdometry, InboundCheck::TrajectorySetpoint,
                         InboundCheck::OffboardControlMode, InboundCheck::VehicleCommand, InboundCheck::TimesyncRequest,
                         InboundCheck::SortiePlanChunk}) {
    EXPECT_EQ(parse_inbound_check(to_string(k)), k);
  }
  EXPECT_FALSE(parse_inbound_check("trust_me"));
  EXPECT_STREQ(uorb_message_of(InboundCheck::TrajectorySetpoint), "offboard_trajectory_setpoint");
  EXPECT_STREQ(to_string(Reject::NoTimesync), "no_timesync");
}

TEST(RateLimiter, AllowsTheRateWithBurstsAndNoMore) {
  RateLimiter r(10.0, 3.0);
  uint64_t t = 1'000'000;
  int allowed = 0;
  for (int i = 0; i < 10; ++i) allowed += r.allow(t);  // a burst of 10 at once
  EXPECT_EQ(allowed, 3);
  allowed = 0;
  for (int i = 0; i < 1000; ++i) allowed += r.allow(t += 10'000);  // 100 Hz for 10 s
  EXPECT_NEAR(allowed, 100, 2);
  RateLimiter back(10.0, 1.0);
  EXPECT_TRUE(back.allow(5'000'000));
  EXPECT_FALSE(back.allow(4'000'000)) << "an earlier time gives no tokens";
  RateLimiter unlimited(0, 1);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(unlimited.allow(t));
}

TEST(TimeSync, ConvergesToTheOffsetWithinHalfTheRoundTrip) {
  TimeSyncEstimator e;
  const int64_t offset = 123'456'789;  // companion ahead of the vehicle
  uint64_t vehicle = 1'000'000;
  for (int i = 0; i < 10; ++i) {
    const uint64_t t0 = vehicle + offset;
    const uint64_t t1 = vehicle + 300;      // 300 us there
    const uint64_t t2 = t1 + 2000;          // 2 ms in the bridge
    const uint64_t t3 = t2 + 500 + offset;  // 500 us back: asymmetric
    e.update({t0, t1, t2, t3}, t2);
    EXPECT_EQ(e.converged(t2), i >= 4) << i;
    vehicle += 100'000;
  }
  EXPECT_EQ(e.rtt_us(), 800u);
  EXPECT_LE(std::llabs(e.offset_us() - offset), 400) << "error bounded by rtt/2";
  EXPECT_EQ(e.to_vehicle(vehicle + offset) - static_cast<int64_t>(vehicle), offset - e.offset_us());
  EXPECT_FALSE(e.converged(vehicle + 6'000'000)) << "expires without exchanges";
}

TEST(TimeSync, IgnoresSlowExchangesAndOneOutlierButFollowsAClockStep) {
  TimeSyncEstimator e;
  uint64_t v = 1'000'000;
  auto exchange = [&](int64_t offset, uint64_t rtt) {
    const TimeSyncExchange x{v + offset, v + rtt / 2, v + rtt / 2 + 100, v + rtt + 100 + offset};
    v += 100'000;
    return e.update(x, v);
  };
  for (int i = 0; i < 6; ++i) exchange(5000, 1000);
  EXPECT_EQ(exchange(5000, 50'000), TimeSyncEstimator::Result::RejectedRtt);
  EXPECT_EQ(exchange(900'000, 1000), TimeSyncEstimator::Result::RejectedOutlier);
  EXPECT_NEAR(static_cast<double>(e.offset_us()), 5000.0, 10.0);
  EXPECT_EQ(exchange(900'000, 1000), TimeSyncEstimator::Result::RejectedOutlier);
  EXPECT_EQ(exchange(900'000, 1000), TimeSyncEstimator::Result::Restarted);
  EXPECT_NEAR(static_cast<double>(e.offset_us()), 900'000.0, 10.0);
  EXPECT_FALSE(e.converged(v)) << "a restarted estimate has to converge again";
  EXPECT_EQ(e.update({10, 20, 15, 30}, v), TimeSyncEstimator::Result::RejectedRtt) << "t2 before t1";
}

}  // namespace
}  // namespace omnindt::dds
