// The codec against fastddsgen (-typeros2, fastcdr 1.0, the serialiser ROS 2's rmw_fastrtps uses),
// for every generated type in both directions, plus field-by-field goldens built with fastddsgen's
// own setters for types that cover every primitive kind and alignment case.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "dds/CdrCodec.hpp"
#include "dds/FastddsgenRegistry.hpp"
#include "omnindt_msgs/NdtMissionStatusPubSubTypes.h"
#include "px4_msgs/VehicleCommandPubSubTypes.h"
#include "px4_msgs/VehicleOdometryPubSubTypes.h"
#include "px4_msgs/VehicleStatusPubSubTypes.h"
#include "uorb/topics/ndt_mission_status.hpp"
#include "uorb/topics/vehicle_command.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"

namespace omnindt::dds {
namespace {

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

// The uORB message whose codec we check each wire type with: itself for omnindt_msgs, the
// same-named one of ours for px4_msgs (every px4_msgs layout we ship mirrors one of ours).
const MessageDesc *source_for(const MessageDesc &wire) {
  if (wire.has_uorb_layout()) return &wire;
  for (const MessageDesc *m : all_messages()) {
    if (m->has_uorb_layout() && std::strcmp(m->name, wire.name) == 0) return m;
  }
  return nullptr;
}

MappingOptions options_for(const MessageDesc &wire) {
  MappingOptions o;
  if (std::strcmp(wire.ros_type, "px4_msgs/msg/VehicleStatus") == 0) o.drop = {"failure_detector_status"};
  return o;
}

// Random values in every field of a uORB struct (NaN and Inf included; bools as any byte).
void randomise(const MessageDesc &m, uint8_t *base, std::mt19937 &rng) {
  std::uniform_int_distribution<int> byte(0, 255);
  for (const FieldDesc &f : m.field_span()) {
    const uint32_t n = f.array_len ? f.array_len : 1;
    uint8_t *p = base + f.uorb_offset;
    if (f.kind == FieldKind::Nested) {
      for (uint32_t i = 0; i < n; ++i) randomise(*f.nested, p + i * f.nested->uorb_size, rng);
      continue;
    }
    for (uint32_t i = 0; i < n * kind_size(f.kind); ++i) p[i] = static_cast<uint8_t>(byte(rng));
    if (f.kind == FieldKind::Float32 && byte(rng) < 40) {
      const float special[] = {NAN, INFINITY, -0.0f};
      std::memcpy(p, &special[byte(rng) % 3], 4);
    }
  }
}

std::vector<uint8_t> bytes(const Payload &p) { return {p.data, p.data + p.length}; }

TEST(FastddsgenGolden, EveryTypeRoundTripsThroughFastddsgenByteForByte) {
  std::mt19937 rng(20261216);
  int checked = 0;
  for (const FastddsgenType &ft : fastddsgen_types()) {
    SCOPED_TRACE(ft.ros_type);
    const MessageDesc *wire = find_message(ft.ros_type);
    ASSERT_NE(wire, nullptr) << "fastddsgen type without a descriptor";
    const MessageDesc *src = source_for(*wire);
    ASSERT_NE(src, nullptr);
    auto codec = CdrCodec::create(*src, wire, options_for(*wire));
    ASSERT_TRUE(codec.ok()) << codec.error();
    auto theirs = ft.make();
    EXPECT_STREQ(theirs->getName(), wire->dds_type);
    EXPECT_EQ(theirs->m_typeSize, (codec.value().max_body_size() + 3) / 4 * 4 + 4) << "max size differs";
    void *obj = theirs->createData();
    std::vector<uint64_t> sample(src->uorb_size / 8 + 1), back(src->uorb_size / 8 + 1);
    for (int round = 0; round < 50; ++round) {
      randomise(*src, reinterpret_cast<uint8_t *>(sample.data()), rng);
      Payload ours(codec.value().serialized_size());
      ours.length = codec.value().serialize(sample.data(), ours.data, ours.max_size);
      ASSERT_EQ(ours.length, codec.value().serialized_size());
      // ours -> fastddsgen -> bytes again: identical.
      ASSERT_TRUE(theirs->deserialize(&ours, obj));
      EXPECT_EQ(theirs->getSerializedSizeProvider(obj)(), ours.length);
      Payload again(theirs->m_typeSize);
      ASSERT_TRUE(theirs->serialize(obj, &again));
      ASSERT_EQ(bytes(again), bytes(ours)) << "round " << round;
      // fastddsgen's bytes -> ours -> bytes again: identical.
      ASSERT_EQ(codec.value().deserialize(again.data, again.length, back.data()), DecodeError::None);
      Payload twice(codec.value().serialized_size());
      twice.length = codec.value().serialize(back.data(), twice.data, twice.max_size);
      ASSERT_EQ(bytes(twice), bytes(again));
    }
    theirs->deleteData(obj);
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(all_messages().size())) << "every descriptor has a fastddsgen type";
}

// Serialises a fastddsgen object the way its PubSubType does (little endian, DDS_CDR).
template <class T>
std::vector<uint8_t> fastddsgen_bytes(const T &obj, eprosima::fastcdr::Cdr::Endianness endian =
                                                          eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS) {
  std::vector<char> buf(4096);
  eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
  eprosima::fastcdr::Cdr ser(fb, endian, eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  obj.serialize(ser);
  return {buf.data(), buf.data() + ser.getSerializedDataLength()};
}

template <class T>
std::vector<uint8_t> codec_bytes(const char *wire, const T &uorb, const MappingOptions &o = {}) {
  const MessageDesc *w = find_message(wire);
  const MessageDesc *src = find_uorb_message(T::kUorbName);
  auto codec = CdrCodec::create(*src, w, o);
  EXPECT_TRUE(codec.ok()) << codec.error();
  std::vector<uint8_t> out(codec.value().serialized_size());
  codec.value().serialize(&uorb, out.data(), static_cast<uint32_t>(out.size()));
  return out;
}

struct Odom : vehicle_odometry_s {
  static constexpr const char *kUorbName = "vehicle_odometry";
};
struct Cmd : vehicle_command_s {
  static constexpr const char *kUorbName = "vehicle_command";
};
struct Ndt : ndt_mission_status_s {
  static constexpr const char *kUorbName = "ndt_mission_status";
};
struct Status : vehicle_status_s {
  static constexpr const char *kUorbName = "vehicle_status";
};

TEST(FastddsgenGolden, VehicleOdometryFieldByField) {
  px4_msgs::msg::VehicleOdometry t;
  Odom o{};
  o.timestamp = 0x0102030405060708ULL;
  o.timestamp_sample = 12345678901ULL;
  o.pose_frame = 1;
  const float pos[3] = {1.5f, -2.25f, NAN};
  const float q[4] = {0.70710678f, 0.f, 0.f, 0.70710678f};
  std::memcpy(o.position, pos, sizeof pos);
  std::memcpy(o.q, q, sizeof q);
  o.velocity_frame = 3;
  o.velocity[0] = 0.1f;
  o.angular_velocity[2] = -0.5f;
  o.position_variance[1] = 0.01f;
  o.orientation_variance[0] = 0.002f;
  o.velocity_variance[2] = 0.3f;
  o.reset_counter = 7;
  o.quality = -1;
  t.timestamp(o.timestamp);
  t.timestamp_sample(o.timestamp_sample);
  t.pose_frame(o.pose_frame);
  t.position({pos[0], pos[1], pos[2]});
  t.q({q[0], q[1], q[2], q[3]});
  t.velocity_frame(o.velocity_frame);
  t.velocity({0.1f, 0.f, 0.f});
  t.angular_velocity({0.f, 0.f, -0.5f});
  t.position_variance({0.f, 0.01f, 0.f});
  t.orientation_variance({0.002f, 0.f, 0.f});
  t.velocity_variance({0.f, 0.f, 0.3f});
  t.reset_counter(7);
  t.quality(-1);
  EXPECT_EQ(codec_bytes("px4_msgs/msg/VehicleOdometry", o), fastddsgen_bytes(t));
}

TEST(FastddsgenGolden, VehicleCommandAlignsDoublesToEightAfterTheHeader) {
  px4_msgs::msg::VehicleCommand t;
  Cmd c{};
  c.timestamp = 99;
  c.param1 = 1.f;
  c.param2 = 21196.f;
  c.param3 = NAN;
  c.param4 = -3.f;
  c.param5 = 47.123456789;
  c.param6 = -122.5;
  c.param7 = 2.5f;
  c.command = 400;
  c.target_system = 1;
  c.target_component = 1;
  c.source_system = 255;
  c.source_component = 4097;
  c.confirmation = 2;
  c.from_external = true;
  t.timestamp(99);
  t.param1(1.f);
  t.param2(21196.f);
  t.param3(NAN);
  t.param4(-3.f);
  t.param5(47.123456789);
  t.param6(-122.5);
  t.param7(2.5f);
  t.command(400);
  t.target_system(1);
  t.target_component(1);
  t.source_system(255);
  t.source_component(4097);
  t.confirmation(2);
  t.from_external(true);
  EXPECT_EQ(codec_bytes("px4_msgs/msg/VehicleCommand", c), fastddsgen_bytes(t));
}

TEST(FastddsgenGolden, NdtMissionStatusInDeclarationOrderNotStructOrder) {
  omnindt_msgs::msg::NdtMissionStatus t;
  Ndt n{};
  n.timestamp = 5000000;
  n.phase = ndt_mission_status_s::PHASE_MEASURE;
  n.progress = 0.5f;
  n.point_id = 42;
  n.cycle = 3;
  n.cycles_ok = 10;
  n.cycles_failed = 1;
  n.point_index = 4;
  n.point_count = 9;
  n.reseats = 2;
  n.source = ndt_mission_status_s::SOURCE_COMMAND;
  n.last_reason = ndt_mission_status_s::REASON_NO_READING;
  n.active = true;
  t.timestamp(5000000);
  t.phase(6);
  t.progress(0.5f);
  t.point_id(42);
  t.cycle(3);
  t.cycles_ok(10);
  t.cycles_failed(1);
  t.point_index(4);
  t.point_count(9);
  t.reseats(2);
  t.source(2);
  t.last_reason(5);
  t.active(true);
  EXPECT_EQ(codec_bytes("omnindt_msgs/msg/NdtMissionStatus", n), fastddsgen_bytes(t));
}

TEST(FastddsgenGolden, VehicleStatusFillsWhatWeDoNotHave) {
  px4_msgs::msg::VehicleStatus t;
  Status s{};
  s.timestamp = 1;
  s.armed_time = 2;
  s.takeoff_time = 3;
  s.arming_state = vehicle_status_s::ARMING_STATE_ARMED;
  s.nav_state = vehicle_status_s::NAVIGATION_STATE_OFFBOARD;
  s.nav_state_user_intention = vehicle_status_s::NAVIGATION_STATE_POSCTL;
  s.failure_detector_status = vehicle_status_s::FAILURE_VISION_LOST;  // our bits: dropped, PX4's differ
  s.failsafe = true;
  s.pre_flight_checks_pass = true;
  s.vision_lost = true;  // ours only: stays on the vehicle
  t.timestamp(1);
  t.armed_time(2);
  t.takeoff_time(3);
  t.arming_state(2);
  t.nav_state(14);
  t.nav_state_user_intention(2);
  t.failsafe(true);
  t.pre_flight_checks_pass(true);
  t.vehicle_type(1);
  t.system_id(7);
  MappingOptions o;
  o.drop = {"failure_detector_status"};
  o.fill = {{"vehicle_type", 1}, {"system_id", 7}};
  EXPECT_EQ(codec_bytes("px4_msgs/msg/VehicleStatus", s, o), fastddsgen_bytes(t));
}

TEST(FastddsgenGolden, BigEndianSamplesDecodeToTheSameValues) {
  px4_msgs::msg::VehicleCommand t;
  t.timestamp(123456789);
  t.param5(3.25);
  t.param7(-1.5f);
  t.command(31010);
  t.source_component(513);
  t.from_external(true);
  const std::vector<uint8_t> be = fastddsgen_bytes(t, eprosima::fastcdr::Cdr::BIG_ENDIANNESS);
  ASSERT_EQ(be[1], 0x00);  // CDR_BE
  auto codec = CdrCodec::create(*find_uorb_message("vehicle_command"), find_message("px4_msgs/msg/VehicleCommand"));
  ASSERT_TRUE(codec.ok());
  vehicle_command_s c{};
  ASSERT_EQ(codec.value().deserialize(be.data(), static_cast<uint32_t>(be.size()), &c), DecodeError::None);
  EXPECT_EQ(c.timestamp, 123456789u);
  EXPECT_EQ(c.param5, 3.25);
  EXPECT_EQ(c.param7, -1.5f);
  EXPECT_EQ(c.command, 31010u);
  EXPECT_EQ(c.source_component, 513);
  EXPECT_TRUE(c.from_external);
}

}  // namespace
}  // namespace omnindt::dds
