#pragma once
// One inbound DDS sample from arbitrary bytes, through exactly what the bridge does to it (decode
// with the topic's codec, rate limit, checks, time conversion), without Fast DDS: the body of the
// libFuzzer target of issue 13 (`LLVMFuzzerTestOneInput` calls it) and of the random test in
// InboundFuzz_test.cpp. Byte 0 picks the subscription of the shipped table, bytes 1..16 the
// clock (arrival time, offset, synced), the rest is the serialized sample.
// Returns true if the sample would reach the bus; then `published` holds it.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace omnindt::dds {

struct InboundFuzzResult {
  bool accepted{false};
  int subscription{-1};
  const char *message{nullptr};     // uORB message of the subscription ("vehicle_command", ...)
  std::vector<uint64_t> published;  // the uORB struct, when accepted
};

InboundFuzzResult fuzz_inbound_sample(const uint8_t *data, size_t size);

}  // namespace omnindt::dds
