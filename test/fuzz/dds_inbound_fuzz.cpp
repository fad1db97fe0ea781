// DDS inbound samples (lib/dds): decode with the topic's CDR codec, rate limit, inbound checks
// and time conversion, exactly as dds_bridge handles a sample from a companion, through the
// library's own entry point (lib/dds/InboundFuzz.hpp: byte 0 the subscription, bytes 1..16 the
// clock, the rest the serialized sample).

#include <cstdint>

#include "dds/InboundFuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const omnindt::dds::InboundFuzzResult r = omnindt::dds::fuzz_inbound_sample(data, size);
  if (r.accepted && (r.message == nullptr || r.published.empty())) __builtin_trap();
  return 0;
}
