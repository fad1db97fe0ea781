#include "dds/InboundFuzz.hpp"

#include <cstring>

#include "dds/InboundChecks.hpp"
#include "dds/TopicTable.hpp"

namespace omnindt::dds {

namespace {
// The subscriptions of the shipped table, built once (the fuzzer calls us millions of times).
const TopicTable &table() {
  static const TopicTable t = [] {
    auto loaded = load_topic_table(OMNINDT_DDS_TOPICS_FILE);
    return loaded.ok() ? loaded.value() : TopicTable{};
  }();
  return t;
}
}  // namespace

InboundFuzzResult fuzz_inbound_sample(const uint8_t *data, size_t size) {
  InboundFuzzResult r;
  const TopicTable &t = table();
  if (t.subscriptions.empty() || size < 17) return r;
  r.subscription = data[0] % static_cast<int>(t.subscriptions.size());
  const TopicEntry &e = t.subscriptions[static_cast<size_t>(r.subscription)];
  r.message = e.meta->o_message;
  InboundClock clock;
  uint64_t arrival;
  int64_t offset;
  std::memcpy(&arrival, data + 1, 8);
  std::memcpy(&offset, data + 9, 8);
  clock.arrival_us = arrival >> 8;  // keep sums of times and offsets far from overflow
  clock.offset_us = offset >> 8;
  clock.synced = (data[1] & 1) != 0;
  std::vector<uint64_t> sample(e.meta->o_size / 8 + 1);
  if (e.codec->deserialize(data + 17, static_cast<uint32_t>(size - 17), sample.data()) != DecodeError::None) return r;
  InboundChecker checker;
  if (e.check == InboundCheck::TrajectorySetpoint) {
    offboard_control_mode_s mode{};  // a heartbeat first, so the setpoint rules are reached
    mode.position = mode.velocity = mode.acceleration = true;
    checker.offboard_control_mode(mode, clock);
  }
  if (checker.check(e.check, sample.data(), clock)) return r;
  r.accepted = true;
  r.published = std::move(sample);
  return r;
}

}  // namespace omnindt::dds
