#pragma once
// The Cygnus-style thickness gauge serial protocol (Cygnus 1 / Mini ROV manuals): transmit-only,
// 2400 baud 8N1, 4 packets per second.
//   reading:     SOH(0x01) STATUS D0 D1 D2 D3 ETB(0x17)   four ASCII digits, D0 most significant,
//                                                        leading zeros sent as spaces
//   no reading:  SOH STATUS ETB
// STATUS: b7 gauge type (1 = Mark2+; Mark1 is "not used"), b6 resolution (1 = high: 0.05 mm /
// 0.002 in; 0 = low: 0.1 mm / 0.005 in), b5 units (0 = mm, 1 = inch), b4 range (1 = high),
// b3-b2 echo count 0..3, b1 calibration (1 = remote), b0 no-reading.
// The decimal point is implied by units, resolution and range together:
//                      low range   high range (values that would need 5 digits)
//   mm, high res.       xx.xx       xxx.x
//   mm, low res.        xxx.x       xxx.x
//   inch, either res.   x.xxx       xx.xx
// Values are scaled to a 6400 m/s sound velocity: true thickness = value * v_material / 6400.
// The protocol has no checksum: the parser's only defences are the framing and the character
// checks below, so it rejects every frame that is not exactly one of the two shapes.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "echometer/GaugeProtocol.hpp"

namespace omnindt::echometer::cygnus {

inline constexpr uint8_t kSoh = 0x01;
inline constexpr uint8_t kEtb = 0x17;
inline constexpr double kReferenceVelocity = 6400.0;  // m/s
inline constexpr int kDigits = 4;

struct Status {
  bool mark2{true};               // b7
  bool high_resolution{true};     // b6
  Units units{Units::kMillimetre};  // b5
  bool high_range{false};         // b4
  uint8_t echo_count{0};          // b3..b2 (0..3)
  bool remote_calibration{true};  // b1
  bool no_reading{false};         // b0

  uint8_t pack() const;
  static Status unpack(uint8_t byte);
  bool operator==(const Status &) const = default;
};

// Digits after the implied decimal point for a status (the table above).
int decimals(const Status &s);
// The nominal resolution the status announces, in mm (0.05 / 0.1 mm, 0.002 / 0.005 in).
double resolutionMm(const Status &s);

// Why a frame was rejected.
enum class FrameError : uint8_t {
  kMark1Status,     // gauge-type bit clear: not a Mark2+ status (allowed with accept_mark1)
  kBadStatus,       // SOH or ETB where the status byte belongs
  kBadDigit,        // neither an ASCII digit nor a leading space in D0..D3
  kBlankDigits,     // four spaces: no value
  kZeroValue,       // a reading of zero ("0000", "   0"): no gauge sends one, it sends a no-reading
  kMissingDigits,   // ETB before four digits of a reading (reading status on a short frame)
  kUnexpectedDigits,  // digits after a no-reading status
  kWrongTerminator,   // the byte after the last digit (or after a no-reading status) is not ETB
  kTruncated,       // an SOH inside a frame: the frame is abandoned and a new one starts there
  kTimeout,         // the rest of a partial frame never came (ParserOptions::frame_timeout_us)
  kCount
};
const char *toString(FrameError e);

class Parser final : public GaugeParser {
 public:
  struct Options {
    ParserOptions common{};
    bool accept_mark1{false};  // real gauges always send b7 = 1; a clear b7 is taken as noise
  };

  Parser() : Parser(Options{}) {}
  explicit Parser(const Options &options) : options_(options) {}

  const char *name() const override { return "cygnus"; }
  void feed(std::span<const uint8_t> bytes, uint64_t now_us, std::vector<GaugePacket> &out) override;
  void reset() override { state_ = State::kHunt; }
  void configure(const ParserOptions &options) override { options_.common = options; }
  const ParserCounters &counters() const override { return counters_; }
  const char *lastError() const override;

  uint64_t frameErrors(FrameError e) const { return frame_errors_[static_cast<size_t>(e)]; }

 private:
  enum class State : uint8_t { kHunt, kStatus, kBody, kReadingEnd, kNoReadingEnd };
  void step(uint8_t byte, uint64_t now_us, std::vector<GaugePacket> &out);
  void reject(FrameError e);
  void emit(uint64_t now_us, std::vector<GaugePacket> &out);

  Options options_;
  State state_{State::kHunt};
  uint8_t status_{0};
  uint8_t digit_count_{0};
  bool seen_digit_{false};
  uint32_t digits_value_{0};
  uint64_t last_byte_us_{0};
  ParserCounters counters_{};
  std::array<uint64_t, static_cast<size_t>(FrameError::kCount)> frame_errors_{};
  int last_error_{-1};
};

// The exact bytes a gauge sends.
struct Frame {
  std::array<uint8_t, 7> bytes{};
  uint8_t size{0};
  std::span<const uint8_t> span() const { return {bytes.data(), size}; }
};

// The gauge's settings that shape a frame (the rest of the status comes from the value).
struct Settings {
  bool high_resolution{true};
  Units units{Units::kMillimetre};
  bool remote_calibration{true};
  bool mark2{true};
};

// A reading of `thickness_mm` (at the 6400 m/s reference) as the gauge sends it: converted to
// the units, rounded to the resolution, range chosen as the gauge auto-ranges, leading zeros as
// spaces. Refused: not finite, rounds to zero or below, beyond 999.9 mm / 99.99 in, echo count > 3.
Expected<Frame> encodeReading(double thickness_mm, uint8_t echo_count, const Settings &settings);
Frame encodeNoReading(const Settings &settings, uint8_t echo_count = 0);

}  // namespace omnindt::echometer::cygnus
