// The codec on its own: mapping rules, refusals, bools, malformed input, fixed golden bytes (the
// wire format pinned independently of fastddsgen), and the generated type table itself.
#include "dds/CdrCodec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <string>

#include "uorb/topics/offboard_control_mode.hpp"
#include "uorb/topics/timesync.hpp"
#include "uorb/topics/vehicle_attitude.hpp"
#include "uorb/topics/vehicle_status.hpp"

namespace omnindt::dds {
namespace {

std::string hex(const uint8_t *p, size_t n) {
  std::string s;
  char b[3];
  for (size_t i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%02x", p[i]);
    s += b;
  }
  return s;
}

const MessageDesc &ours(const char *uorb) {
  const MessageDesc *m = find_uorb_message(uorb);
  EXPECT_NE(m, nullptr) << uorb;
  return *m;
}

TEST(TypeTable, NamesHashesAndLookupsFollowRos2Conventions) {
  const MessageDesc *odom = find_message("px4_msgs/msg/VehicleOdometry");
  ASSERT_NE(odom, nullptr);
  EXPECT_STREQ(odom->dds_type, "px4_msgs::msg::dds_::VehicleOdometry_");
  EXPECT_EQ(find_message("px4_msgs::msg::dds_::VehicleOdometry_"), odom);
  // rosidl's hash of px4_msgs/msg/VehicleOdometry (from a px4_msgs build's generated type support).
  EXPECT_STREQ(odom->type_hash, "RIHS01_4295b96ad312084aa35c84bdcec65ba2f57eb4f6a293d57d52d95acbe99ff817");
  const MessageDesc &status = ours("ndt_mission_status");
  EXPECT_STREQ(status.dds_type, "omnindt_msgs::msg::dds_::NdtMissionStatus_");
  EXPECT_STREQ(status.ros_type, "omnindt_msgs/msg/NdtMissionStatus");
  std::set<std::string> hashes;
  for (const MessageDesc *m : all_messages()) {
    EXPECT_EQ(std::strlen(m->type_hash), 7u + 64u) << m->ros_type;
    hashes.insert(m->type_hash);
  }
  EXPECT_EQ(hashes.size(), all_messages().size()) << "type name is part of the hash: all differ";
  EXPECT_EQ(find_message("nope/msg/Nothing"), nullptr);
}

TEST(CdrCodec, EveryOmnindtTypeHasAnIdentityCodec) {
  for (const MessageDesc *m : all_messages()) {
    if (!m->has_uorb_layout()) continue;
    auto c = CdrCodec::create(*m);
    ASSERT_TRUE(c.ok()) << m->ros_type << ": " << c.error();
    EXPECT_TRUE(c.value().unsent_fields().empty()) << m->ros_type;
    EXPECT_TRUE(c.value().filled_fields().empty()) << m->ros_type;
    EXPECT_EQ(c.value().serialized_size(), cdr_body_size(*m) + 4);
  }
}

TEST(CdrCodec, FixedGoldenBytesOfVehicleAttitude) {
  vehicle_attitude_s a{};
  a.timestamp = 0x1122334455667788ULL;
  a.timestamp_sample = 1;
  a.q[0] = 1.0f;
  a.delta_q_reset[3] = -2.0f;
  a.quat_reset_counter = 9;
  auto c = CdrCodec::create(ours("vehicle_attitude"), find_message("px4_msgs/msg/VehicleAttitude"));
  ASSERT_TRUE(c.ok()) << c.error();
  uint8_t buf[128];
  const uint32_t n = c.value().serialize(&a, buf, sizeof buf);
  // header | timestamp | timestamp_sample | q[4] | delta_q_reset[4] | quat_reset_counter
  EXPECT_EQ(hex(buf, n),
            "00010000"
            "8877665544332211"
            "0100000000000000"
            "0000803f000000000000000000000000"
            "000000000000000000000000000000c0"
            "09");
}

TEST(CdrCodec, DeclarationOrderWithPaddingBeforeEightByteFields) {
  // Timesync: u64 timestamp, u32 client_id, u32 seq, u64 client_send (no padding), ...
  // u32 previous_seq at 40, then u64 previous_client_receive aligned to 48.
  timesync_s t{};
  t.timestamp = 1;
  t.client_id = 2;
  t.seq = 3;
  t.client_send = 4;
  t.server_receive = 5;
  t.server_send = 6;
  t.previous_seq = 7;
  t.previous_client_receive = 8;
  auto c = CdrCodec::create(ours("timesync"));
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c.value().serialized_size(), 4u + 56u);
  uint8_t buf[64];
  ASSERT_EQ(c.value().serialize(&t, buf, sizeof buf), 60u);
  EXPECT_EQ(buf[4 + 40], 7);
  for (int i = 44; i < 48; ++i) EXPECT_EQ(buf[4 + i], 0) << "padding is zero";
  EXPECT_EQ(buf[4 + 48], 8);
}

TEST(CdrCodec, SameNamedFieldsOfDifferentTypesAreRefusedWithTheFieldNamed) {
  auto c = CdrCodec::create(ours("vehicle_status"), find_message("px4_msgs/msg/VehicleStatus"));
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().find("failure_detector_status"), std::string::npos) << c.error();
  EXPECT_NE(c.error().find("uint8"), std::string::npos);
  EXPECT_NE(c.error().find("uint16"), std::string::npos);
  MappingOptions o;
  o.drop = {"failure_detector_status"};
  auto ok = CdrCodec::create(ours("vehicle_status"), find_message("px4_msgs/msg/VehicleStatus"), o);
  ASSERT_TRUE(ok.ok()) << ok.error();
  const auto &unsent = ok.value().unsent_fields();
  EXPECT_NE(std::find(unsent.begin(), unsent.end(), "vision_lost"), unsent.end());
  EXPECT_NE(std::find(unsent.begin(), unsent.end(), "failure_detector_status"), unsent.end());
  const auto &filled = ok.value().filled_fields();
  EXPECT_NE(std::find(filled.begin(), filled.end(), "executor_in_charge"), filled.end());
}

TEST(CdrCodec, DropAndFillNameExistingFieldsOnly) {
  MappingOptions o;
  o.drop = {"no_such_field"};
  EXPECT_FALSE(CdrCodec::create(ours("vehicle_attitude"), find_message("px4_msgs/msg/VehicleAttitude"), o).ok());
  MappingOptions f;
  f.fill = {{"q", 1.0}};  // an array is fine: every element gets the value
  EXPECT_TRUE(CdrCodec::create(ours("vehicle_attitude"), find_message("px4_msgs/msg/VehicleAttitude"), f).ok());
  MappingOptions n;
  n.fill = {{"quat_reset_counter", NAN}};
  EXPECT_FALSE(CdrCodec::create(ours("vehicle_attitude"), find_message("px4_msgs/msg/VehicleAttitude"), n).ok());
}

TEST(CdrCodec, BoolsGoOutAsZeroOrOneAndOtherBytesAreRefusedOnTheWayIn) {
  offboard_control_mode_s m{};
  uint8_t garbage = 0x5a;
  std::memcpy(&m.position, &garbage, 1);  // what an uninitialised bool may hold
  auto c = CdrCodec::create(ours("offboard_control_mode"));
  ASSERT_TRUE(c.ok());
  uint8_t buf[32];
  const uint32_t n = c.value().serialize(&m, buf, sizeof buf);
  ASSERT_EQ(n, 4u + 8u + 7u);
  EXPECT_EQ(buf[4 + 8], 1);
  offboard_control_mode_s back{};
  EXPECT_EQ(c.value().deserialize(buf, n, &back), DecodeError::None);
  EXPECT_TRUE(back.position);
  buf[4 + 9] = 2;
  EXPECT_EQ(c.value().deserialize(buf, n, &back), DecodeError::Bool);
}

TEST(CdrCodec, MalformedInputIsRefusedWithoutReadingPastTheEnd) {
  auto c = CdrCodec::create(ours("vehicle_attitude"));
  ASSERT_TRUE(c.ok());
  vehicle_attitude_s a{};
  std::vector<uint8_t> buf(c.value().serialized_size());
  c.value().serialize(&a, buf.data(), static_cast<uint32_t>(buf.size()));
  for (uint32_t len = 0; len < buf.size(); ++len) {
    std::vector<uint8_t> cut(buf.begin(), buf.begin() + len);  // exact size: ASan sees any over-read
    EXPECT_NE(c.value().deserialize(cut.data(), len, &a), DecodeError::None) << len;
  }
  std::vector<uint8_t> xcdr2 = buf;
  xcdr2[1] = 0x07;  // D_CDR2_LE
  EXPECT_EQ(c.value().deserialize(xcdr2.data(), static_cast<uint32_t>(xcdr2.size()), &a), DecodeError::Encapsulation);
  std::vector<uint8_t> pl = buf;
  pl[1] = 0x03;  // PL_CDR_LE
  EXPECT_EQ(c.value().deserialize(pl.data(), static_cast<uint32_t>(pl.size()), &a), DecodeError::Encapsulation);
  uint8_t small[8];
  EXPECT_EQ(c.value().serialize(&a, small, sizeof small), 0u) << "refuses a short output buffer";
}

TEST(CdrCodec, WireFieldsWeLackDecodeIntoNothingAndOursStayZero) {
  // px4 VehicleStatus has ~40 fields; ours 12. Decoding a PX4 sample fills only ours.
  MappingOptions o;
  o.drop = {"failure_detector_status"};
  auto c = CdrCodec::create(ours("vehicle_status"), find_message("px4_msgs/msg/VehicleStatus"), o);
  ASSERT_TRUE(c.ok());
  vehicle_status_s s{};
  s.nav_state = 14;
  s.arming_checks_failed = 77;  // ours only
  std::vector<uint8_t> buf(c.value().serialized_size());
  c.value().serialize(&s, buf.data(), static_cast<uint32_t>(buf.size()));
  vehicle_status_s back;
  std::memset(&back, 0xff, sizeof back);
  ASSERT_EQ(c.value().deserialize(buf.data(), static_cast<uint32_t>(buf.size()), &back), DecodeError::None);
  EXPECT_EQ(back.nav_state, 14);
  EXPECT_EQ(back.arming_checks_failed, 0u) << "not on the wire: zeroed, not left as it was";
}

}  // namespace
}  // namespace omnindt::dds
