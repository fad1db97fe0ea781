#pragma once
// The seam between the echometer driver and a thickness gauge's serial protocol. A GaugeParser
// turns a byte stream, fed in chunks of any size, into GaugePackets and counts what it had to
// throw away; it never throws and never emits a packet from a frame that failed a check. The
// Cygnus protocol is one implementation (CygnusProtocol.hpp); a Tritex Multigauge (19200 baud,
// alternating measurement/status frames) or an Olympus 38DL (command set) is another parser
// behind this interface, chosen by name with makeParser().

#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "util/Expected.hpp"

namespace omnindt::echometer {

template <class T>
using Expected = omnindt::Expected<T>;

enum class Units : uint8_t { kMillimetre, kInch };

inline constexpr double kMillimetresPerInch = 25.4;

// One packet as the gauge meant it, before any scaling to the material's sound velocity.
struct GaugePacket {
  bool reading{false};                  // false: a no-reading packet (no back-wall echo)
  double thickness_mm{NAN};             // the value in mm at reference_velocity; NaN without a reading
  double value{NAN};                    // the value as sent, in `units`; NaN without a reading
  Units units{Units::kMillimetre};
  double resolution_mm{NAN};            // the gauge's resolution setting (mm)
  double reference_velocity{NAN};       // m/s the value is scaled to: true = thickness_mm * v / reference_velocity
  uint8_t echo_count{0};                // back-wall echoes used
  uint8_t raw_status{0};                // the protocol's status byte as received
  uint64_t time_us{0};                  // the time passed to feed() with the bytes that completed it
};

struct ParserCounters {
  uint64_t bytes{0};          // every byte fed
  uint64_t packets{0};        // packets emitted (readings + no-readings)
  uint64_t readings{0};
  uint64_t no_readings{0};
  uint64_t skipped_bytes{0};  // bytes outside any frame, dropped while hunting for a frame start
  uint64_t bad_frames{0};     // frames started and then rejected by a check
  // What ThicknessSample.error_count carries: bytes skipped to resynchronise plus bad frames.
  uint64_t errors() const { return skipped_bytes + bad_frames; }
};

struct ParserOptions {
  // A partial frame older than this when the next bytes arrive is dropped (0: never). At 2400
  // baud a 7-byte frame takes 29 ms and frames come every 250 ms, so a gap of 100 ms inside a
  // frame means bytes were lost, and gluing the halves of two frames would forge a value.
  uint64_t frame_timeout_us{100000};
};

class GaugeParser {
 public:
  virtual ~GaugeParser() = default;
  virtual const char *name() const = 0;
  // Parses `bytes` that arrived by `now_us` and appends every packet they complete to `out`.
  virtual void feed(std::span<const uint8_t> bytes, uint64_t now_us, std::vector<GaugePacket> &out) = 0;
  // Drops a partial frame (after reopening a port: what follows is not its continuation).
  virtual void reset() = 0;
  // Changes the options common to every protocol (counters and state are kept).
  virtual void configure(const ParserOptions &options) = 0;
  virtual const ParserCounters &counters() const = 0;
  // Why the last rejected frame was rejected ("" if none was).
  virtual const char *lastError() const = 0;
};

// The parser for a protocol by name ("cygnus"); an error lists the known names.
Expected<std::unique_ptr<GaugeParser>> makeParser(std::string_view name, const ParserOptions &options = {});

}  // namespace omnindt::echometer
