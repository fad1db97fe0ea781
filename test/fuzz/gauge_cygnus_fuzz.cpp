// The gauge byte stream (lib/echometer, Cygnus protocol) as the echometer driver reads it: a
// parser from makeParser("cygnus"), fed in chunks of any size at increasing times. Input: byte 0
// the frame timeout (0: none, else n * 10 ms) and bit 7 of byte 1 a Mark1-tolerant parser (not
// reachable by name, so built directly); then chunks of [length][time step in ms][bytes].
// Checked beyond "no crash": every reading is finite, positive and within the protocol's range,
// every byte is counted, and a reset between chunks keeps the counters.

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "FuzzSupport.hpp"
#include "echometer/CygnusProtocol.hpp"

using namespace omnindt::echometer;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  omnindt::fuzz::ByteReader in(data, size);
  ParserOptions options;
  options.frame_timeout_us = static_cast<uint64_t>(in.byte()) * 10000;
  const uint8_t flags = in.byte();
  std::unique_ptr<GaugeParser> parser;
  if (flags & 0x80) {
    cygnus::Parser::Options o;
    o.common = options;
    o.accept_mark1 = true;
    parser = std::make_unique<cygnus::Parser>(o);
  } else {
    auto made = makeParser("cygnus", options);
    if (!made) __builtin_trap();
    parser = std::move(made.value());
  }
  std::vector<GaugePacket> packets;
  uint64_t now_us = 0;
  uint64_t fed = 0;
  while (in.remaining() > 0) {
    const uint8_t length = in.byte();
    const uint8_t step_ms = in.byte();
    now_us += static_cast<uint64_t>(step_ms) * 1000;
    const std::string_view rest = in.rest();
    const size_t n = std::min<size_t>(length, rest.size());
    std::vector<uint8_t> chunk(rest.begin(), rest.begin() + static_cast<std::ptrdiff_t>(n));
    for (size_t i = 0; i < n; ++i) in.byte();
    if (step_ms == 0xff) parser->reset();  // a reopened port
    parser->feed(chunk, now_us, packets);
    fed += n;
  }
  const ParserCounters &c = parser->counters();
  if (c.bytes != fed || c.packets != packets.size() || c.readings + c.no_readings != c.packets) __builtin_trap();
  for (const GaugePacket &p : packets) {
    if (!p.reading) {
      if (!std::isnan(p.thickness_mm)) __builtin_trap();
      continue;
    }
    // At most 9999 counts of the coarsest resolution (0.01 in): 2540 mm.
    if (!std::isfinite(p.thickness_mm) || p.thickness_mm < 0 || p.thickness_mm > 2540.0) __builtin_trap();
    if (!std::isfinite(p.resolution_mm) || p.resolution_mm <= 0) __builtin_trap();
  }
  (void)parser->lastError();
  return 0;
}
