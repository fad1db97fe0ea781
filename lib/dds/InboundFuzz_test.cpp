// Random bytes through the inbound path (what issue 13's fuzzer does for hours, a few hundred
// thousand times here): no crash, and whatever is accepted keeps the promises of InboundChecks.hpp.
#include "dds/InboundFuzz.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <string>

#include "uorb/topics/offboard_trajectory_setpoint.hpp"
#include "uorb/topics/vehicle_command.hpp"
#include "uorb/topics/vehicle_odometry.hpp"

namespace omnindt::dds {
namespace {

bool no_inf(const float *v, int n) {
  for (int i = 0; i < n; ++i) {
    if (std::isinf(v[i])) return false;
  }
  return true;
}

template <class T>
T as(const InboundFuzzResult &r) {
  T t;
  std::memcpy(&t, r.published.data(), sizeof t);
  return t;
}

TEST(InboundFuzz, RandomSamplesNeverCrashAndWhatIsAcceptedKeepsTheRules) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_real_distribution<float> value(-150.f, 150.f);
  std::map<std::string, int> accepted;
  for (int i = 0; i < 200000; ++i) {
    std::vector<uint8_t> buf(17 + static_cast<size_t>(byte(rng)) % 200);
    for (auto &b : buf) b = static_cast<uint8_t>(byte(rng));
    if (i % 4 != 0 && buf.size() > 21) {
      // Plausible samples most of the time: a CDR_LE header, a recent clock, small bytes (valid
      // bools and enums) or floats in a sensible range, so that the checks, not the decoder, decide.
      const uint64_t arrival = (50'000'000ULL + static_cast<uint64_t>(byte(rng))) << 8;
      std::memcpy(buf.data() + 1, &arrival, 8);
      std::memset(buf.data() + 9, 0, 8);
      buf[1] |= 1;
      buf[17] = 0;
      buf[18] = 1;
      buf[19] = buf[20] = 0;
      for (size_t k = 21; k + 4 <= buf.size(); k += 4) {
        const int p = byte(rng);
        if (p < 60) {
          const float f = p < 5 ? INFINITY : p < 15 ? NAN : value(rng);
          std::memcpy(buf.data() + k, &f, 4);
        } else {
          for (size_t j = 0; j < 4; ++j) buf[k + j] = static_cast<uint8_t>(byte(rng) % 3);
        }
      }
    }
    const InboundFuzzResult r = fuzz_inbound_sample(buf.data(), buf.size());
    if (!r.accepted) continue;
    const std::string m = r.message;
    ++accepted[m];
    if (m == "vehicle_odometry") {
      const auto o = as<vehicle_odometry_s>(r);
      EXPECT_TRUE(no_inf(o.position, 3) && no_inf(o.q, 4) && no_inf(o.velocity, 3));
      EXPECT_NE(o.timestamp_sample, 0u);
    } else if (m == "offboard_trajectory_setpoint") {
      const auto s = as<offboard_trajectory_setpoint_s>(r);
      EXPECT_TRUE(no_inf(s.position, 3) && no_inf(s.velocity, 3) && no_inf(s.acceleration, 3));
      for (int k = 0; k < 3; ++k) EXPECT_FALSE(std::fabs(s.position[k]) > 100.f);
    } else if (m == "vehicle_command") {
      const auto c = as<vehicle_command_s>(r);
      EXPECT_TRUE(c.from_external);
      EXPECT_TRUE(c.command == vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM ||
                  c.command == vehicle_command_s::VEHICLE_CMD_DO_SET_MODE ||
                  c.command == vehicle_command_s::VEHICLE_CMD_NAV_TAKEOFF ||
                  c.command == vehicle_command_s::VEHICLE_CMD_NAV_LAND || c.command == vehicle_command_s::VEHICLE_CMD_DO_NDT)
          << c.command;
    }
  }
  for (const auto &[m, n] : accepted) std::printf("accepted %s: %d\n", m.c_str(), n);
  EXPECT_GT(accepted["offboard_trajectory_setpoint"] + accepted["offboard_control_mode"] + accepted["timesync"], 0)
      << "random input reaches acceptance, so the rules behind the decoder are exercised";
}

}  // namespace
}  // namespace omnindt::dds
