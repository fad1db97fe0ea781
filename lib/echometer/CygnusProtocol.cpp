#include "echometer/CygnusProtocol.hpp"

#include <cmath>
#include <string>

namespace omnindt::echometer::cygnus {

namespace {

constexpr uint32_t kPow10[] = {1, 10, 100, 1000, 10000};

bool isDigit(uint8_t b) { return b >= '0' && b <= '9'; }

}  // namespace

uint8_t Status::pack() const {
  return static_cast<uint8_t>((mark2 ? 0x80 : 0) | (high_resolution ? 0x40 : 0) | (units == Units::kInch ? 0x20 : 0) |
                              (high_range ? 0x10 : 0) | ((echo_count & 0x3) << 2) | (remote_calibration ? 0x02 : 0) |
                              (no_reading ? 0x01 : 0));
}

Status Status::unpack(uint8_t b) {
  Status s;
  s.mark2 = (b & 0x80) != 0;
  s.high_resolution = (b & 0x40) != 0;
  s.units = (b & 0x20) != 0 ? Units::kInch : Units::kMillimetre;
  s.high_range = (b & 0x10) != 0;
  s.echo_count = static_cast<uint8_t>((b >> 2) & 0x3);
  s.remote_calibration = (b & 0x02) != 0;
  s.no_reading = (b & 0x01) != 0;
  return s;
}

int decimals(const Status &s) {
  if (s.units == Units::kInch) return s.high_range ? 2 : 3;
  return (s.high_resolution && !s.high_range) ? 2 : 1;
}

double resolutionMm(const Status &s) {
  if (s.units == Units::kInch) return (s.high_resolution ? 0.002 : 0.005) * kMillimetresPerInch;
  return s.high_resolution ? 0.05 : 0.1;
}

const char *toString(FrameError e) {
  switch (e) {
    case FrameError::kMark1Status: return "status without the Mark2+ bit";
    case FrameError::kBadStatus: return "SOH or ETB as status";
    case FrameError::kBadDigit: return "not a digit or leading space";
    case FrameError::kBlankDigits: return "four blank digits";
    case FrameError::kZeroValue: return "a reading of zero";
    case FrameError::kMissingDigits: return "reading status on a short frame";
    case FrameError::kUnexpectedDigits: return "digits after a no-reading status";
    case FrameError::kWrongTerminator: return "wrong terminator";
    case FrameError::kTruncated: return "SOH inside a frame";
    case FrameError::kTimeout: return "partial frame timed out";
    case FrameError::kCount: break;
  }
  return "?";
}

const char *Parser::lastError() const {
  return last_error_ < 0 ? "" : toString(static_cast<FrameError>(last_error_));
}

void Parser::reject(FrameError e) {
  ++counters_.bad_frames;
  ++frame_errors_[static_cast<size_t>(e)];
  last_error_ = static_cast<int>(e);
  state_ = State::kHunt;
}

void Parser::feed(std::span<const uint8_t> bytes, uint64_t now_us, std::vector<GaugePacket> &out) {
  if (bytes.empty()) return;
  const uint64_t timeout = options_.common.frame_timeout_us;
  if (state_ != State::kHunt && timeout > 0 && now_us > last_byte_us_ && now_us - last_byte_us_ > timeout) {
    reject(FrameError::kTimeout);
  }
  counters_.bytes += bytes.size();
  for (const uint8_t b : bytes) step(b, now_us, out);
  last_byte_us_ = now_us;
}

// One byte through the frame state machine. Every SOH starts a frame wherever it appears (a frame
// never contains one: status bytes equal to SOH/ETB are refused, digits are ASCII), so after any
// loss the parser is back in step at the next frame start.
void Parser::step(uint8_t b, uint64_t now_us, std::vector<GaugePacket> &out) {
  if (b == kSoh) {
    if (state_ != State::kHunt) reject(FrameError::kTruncated);
    state_ = State::kStatus;
    return;
  }
  switch (state_) {
    case State::kHunt:
      ++counters_.skipped_bytes;
      return;
    case State::kStatus: {
      if (b == kEtb) {
        reject(FrameError::kBadStatus);
        return;
      }
      const Status s = Status::unpack(b);
      if (!s.mark2 && !options_.accept_mark1) {
        reject(FrameError::kMark1Status);
        return;
      }
      status_ = b;
      digit_count_ = 0;
      seen_digit_ = false;
      digits_value_ = 0;
      state_ = s.no_reading ? State::kNoReadingEnd : State::kBody;
      return;
    }
    case State::kBody:
      if (b == kEtb) {
        reject(FrameError::kMissingDigits);
        return;
      }
      if (b == ' ' && !seen_digit_) {
        ++digit_count_;
      } else if (isDigit(b)) {
        seen_digit_ = true;
        digits_value_ = digits_value_ * 10 + static_cast<uint32_t>(b - '0');
        ++digit_count_;
      } else {
        reject(FrameError::kBadDigit);
        return;
      }
      if (digit_count_ == kDigits) state_ = State::kReadingEnd;
      return;
    case State::kReadingEnd:
      if (b != kEtb) {
        reject(FrameError::kWrongTerminator);
        return;
      }
      if (!seen_digit_) {
        reject(FrameError::kBlankDigits);
        return;
      }
      // A zero is not a thickness: a gauge without an echo sends a no-reading (and our encoder
      // refuses to send zero); taken as 0 mm it would be a wall worn through.
      if (digits_value_ == 0) {
        reject(FrameError::kZeroValue);
        return;
      }
      emit(now_us, out);
      return;
    case State::kNoReadingEnd:
      if (b == kEtb) {
        emit(now_us, out);
      } else {
        reject(b == ' ' || isDigit(b) ? FrameError::kUnexpectedDigits : FrameError::kWrongTerminator);
      }
      return;
  }
}

void Parser::emit(uint64_t now_us, std::vector<GaugePacket> &out) {
  const Status s = Status::unpack(status_);
  GaugePacket p;
  p.reading = !s.no_reading;
  p.units = s.units;
  p.resolution_mm = resolutionMm(s);
  p.reference_velocity = kReferenceVelocity;
  p.echo_count = s.echo_count;
  p.raw_status = status_;
  p.time_us = now_us;
  if (p.reading) {
    p.value = static_cast<double>(digits_value_) / static_cast<double>(kPow10[decimals(s)]);
    p.thickness_mm = s.units == Units::kInch ? p.value * kMillimetresPerInch : p.value;
    ++counters_.readings;
  } else {
    ++counters_.no_readings;
  }
  ++counters_.packets;
  out.push_back(p);
  state_ = State::kHunt;
}

// ---------------------------------------------------------------------------------------------
// Encoder

namespace {

// The count of last-digit units for `value` at `dec` decimals, rounded to a multiple of `step`.
long long quantise(double value, int dec, int step) {
  return std::llround(value * static_cast<double>(kPow10[dec]) / step) * step;
}

}  // namespace

Expected<Frame> encodeReading(double thickness_mm, uint8_t echo_count, const Settings &settings) {
  if (!std::isfinite(thickness_mm)) return Expected<Frame>::failure("thickness is not finite");
  if (echo_count > 3) return Expected<Frame>::failure("echo count " + std::to_string(echo_count) + " > 3");
  Status s;
  s.mark2 = settings.mark2;
  s.high_resolution = settings.high_resolution;
  s.units = settings.units;
  s.remote_calibration = settings.remote_calibration;
  s.echo_count = echo_count;
  const bool inch = settings.units == Units::kInch;
  const double value = inch ? thickness_mm / kMillimetresPerInch : thickness_mm;
  // Resolution in last-digit units of the low range: 0.05 mm = 5 hundredths, 0.002 in = 2 thousandths.
  const int step = inch ? (settings.high_resolution ? 2 : 5) : (settings.high_resolution ? 5 : 1);
  s.high_range = false;
  long long count = quantise(value, decimals(s), step);
  if (count > 9999) {
    // Auto-range: the four most significant digits, one decimal fewer (mm low resolution has
    // one decimal in both ranges, so its range bit only changes the announced range).
    s.high_range = true;
    count = quantise(value, decimals(s), 1);
  }
  if (count <= 0) return Expected<Frame>::failure("thickness rounds to zero or below: send a no-reading");
  if (count > 9999) return Expected<Frame>::failure("thickness beyond the gauge's four digits");
  Frame f;
  f.size = 7;
  f.bytes[0] = kSoh;
  f.bytes[1] = s.pack();
  bool leading = true;
  for (int i = 0; i < kDigits; ++i) {
    const int digit = static_cast<int>((count / kPow10[kDigits - 1 - i]) % 10);
    leading = leading && digit == 0 && i < kDigits - 1;
    f.bytes[static_cast<size_t>(2 + i)] = leading ? ' ' : static_cast<uint8_t>('0' + digit);
  }
  f.bytes[6] = kEtb;
  return f;
}

Frame encodeNoReading(const Settings &settings, uint8_t echo_count) {
  Status s;
  s.mark2 = settings.mark2;
  s.high_resolution = settings.high_resolution;
  s.units = settings.units;
  s.remote_calibration = settings.remote_calibration;
  s.echo_count = static_cast<uint8_t>(echo_count & 0x3);
  s.no_reading = true;
  Frame f;
  f.size = 3;
  f.bytes[0] = kSoh;
  f.bytes[1] = s.pack();
  f.bytes[2] = kEtb;
  return f;
}

// ---------------------------------------------------------------------------------------------

}  // namespace omnindt::echometer::cygnus

namespace omnindt::echometer {

Expected<std::unique_ptr<GaugeParser>> makeParser(std::string_view name, const ParserOptions &options) {
  if (name == "cygnus") {
    cygnus::Parser::Options o;
    o.common = options;
    return std::unique_ptr<GaugeParser>(std::make_unique<cygnus::Parser>(o));
  }
  return Expected<std::unique_ptr<GaugeParser>>::failure("unknown gauge protocol '" + std::string(name) +
                                                         "' (known: cygnus)");
}

}  // namespace omnindt::echometer
