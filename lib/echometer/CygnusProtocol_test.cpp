// The Cygnus protocol: encoder bytes, the decimal-point table, every status byte, and the byte-
// stream corpus of the issue (good packets split at every offset, noise between packets, wrong
// terminators, no-reading packets, leading spaces, garbage and SOH inside frames, timeouts),
// plus seeded property tests: garbage never forges a packet, random bytes never crash.
#include "echometer/CygnusProtocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace omnindt::echometer;
using namespace omnindt::echometer::cygnus;

namespace {

using Bytes = std::vector<uint8_t>;

constexpr uint8_t kHiMmRemote = 0xC2;  // Mark2+, high resolution, mm, low range, 0 echoes, remote

Bytes readingFrame(uint8_t status, const std::string &digits) {
  Bytes b;
  b.reserve(digits.size() + 3);
  b.push_back(kSoh);
  b.push_back(status);
  for (const char c : digits) b.push_back(static_cast<uint8_t>(c));
  b.push_back(kEtb);
  return b;
}
Bytes noReadingFrame(uint8_t status) { return {kSoh, status, kEtb}; }
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes all;
  for (const Bytes &p : parts) all.insert(all.end(), p.begin(), p.end());
  return all;
}
Bytes frameBytes(const Frame &f) { return Bytes(f.span().begin(), f.span().end()); }

std::vector<GaugePacket> parse(Parser &p, const Bytes &bytes, uint64_t t = 0) {
  std::vector<GaugePacket> out;
  p.feed(bytes, t, out);
  return out;
}
std::vector<GaugePacket> parse(const Bytes &bytes) {
  Parser p;
  return parse(p, bytes);
}

// Packets are equal when every field is (NaN equal to NaN).
bool same(const GaugePacket &a, const GaugePacket &b) {
  auto eq = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  return a.reading == b.reading && eq(a.thickness_mm, b.thickness_mm) && eq(a.value, b.value) && a.units == b.units &&
         eq(a.resolution_mm, b.resolution_mm) && eq(a.reference_velocity, b.reference_velocity) &&
         a.echo_count == b.echo_count && a.raw_status == b.raw_status;
}
::testing::AssertionResult same_packets(const std::vector<GaugePacket> &got, const std::vector<GaugePacket> &want) {
  if (got.size() != want.size()) {
    return ::testing::AssertionFailure() << got.size() << " packets, expected " << want.size();
  }
  for (size_t i = 0; i < got.size(); ++i) {
    if (!same(got[i], want[i])) {
      return ::testing::AssertionFailure() << "packet " << i << ": " << got[i].thickness_mm << " status 0x" << std::hex
                                           << int(got[i].raw_status) << ", expected " << std::dec
                                           << want[i].thickness_mm << " status 0x" << std::hex << int(want[i].raw_status);
    }
  }
  return ::testing::AssertionSuccess();
}

// A stream of frames of every kind the gauge sends: both resolutions and units, both ranges, every
// echo count, leading spaces, no-readings.
Bytes referenceStream(size_t &frames) {
  const double values[] = {19.0 * 6400 / 5920, 5.0, 0.05, 99.99, 123.4, 12.7, 300.0};
  Bytes all;
  frames = 0;
  for (const bool hi : {true, false}) {
    for (const Units u : {Units::kMillimetre, Units::kInch}) {
      Settings s{hi, u, true, true};
      for (const double v : values) {
        const auto f = encodeReading(v, static_cast<uint8_t>(frames % 4), s);
        if (!f) continue;
        const Bytes b = frameBytes(f.value());
        all.insert(all.end(), b.begin(), b.end());
        ++frames;
      }
      const Bytes n = frameBytes(encodeNoReading(s, static_cast<uint8_t>(frames % 4)));
      all.insert(all.end(), n.begin(), n.end());
      ++frames;
    }
  }
  return all;
}

// ---------------------------------------------------------------------------------------------
// Encoder

TEST(CygnusEncoder, ReadingHasTheExactBytes) {
  // 19.00 mm of steel (5920 m/s) as a 6400 m/s gauge reads it: 20.5405 mm, shown as 20.55.
  const auto f = encodeReading(19.0 * 6400.0 / 5920.0, 3, Settings{});
  ASSERT_TRUE(f) << f.error();
  EXPECT_EQ(frameBytes(f.value()), (Bytes{0x01, 0xCE, '2', '0', '5', '5', 0x17}));
}

TEST(CygnusEncoder, NoReadingHasTheExactBytes) {
  EXPECT_EQ(frameBytes(encodeNoReading(Settings{})), (Bytes{0x01, 0xC3, 0x17}));
  EXPECT_EQ(frameBytes(encodeNoReading(Settings{false, Units::kInch, false, true}, 2)), (Bytes{0x01, 0xA9, 0x17}));
}

TEST(CygnusEncoder, RoundsToTheResolutionAndSendsLeadingZerosAsSpaces) {
  auto digits = [](double mm, const Settings &s) {
    const auto f = encodeReading(mm, 0, s);
    EXPECT_TRUE(f) << f.error();
    return f ? std::string(f.value().bytes.begin() + 2, f.value().bytes.begin() + 6) : std::string();
  };
  const Settings low{false, Units::kMillimetre, true, true};
  EXPECT_EQ(digits(20.5405, Settings{}), "2055");
  EXPECT_EQ(digits(20.52, Settings{}), "2050");
  EXPECT_EQ(digits(20.5405, low), " 205");
  EXPECT_EQ(digits(5.0, Settings{}), " 500");
  EXPECT_EQ(digits(0.5, Settings{}), "  50");
  EXPECT_EQ(digits(0.05, Settings{}), "   5");
  EXPECT_EQ(digits(0.3, low), "   3");
}

TEST(CygnusEncoder, AutoRangesValuesThatNeedFiveDigits) {
  const auto lo = encodeReading(99.95, 0, Settings{});  // the largest low-range value at 0.05 mm
  ASSERT_TRUE(lo);
  EXPECT_FALSE(Status::unpack(lo.value().bytes[1]).high_range);
  const auto hi = encodeReading(123.456, 0, Settings{});
  ASSERT_TRUE(hi);
  EXPECT_TRUE(Status::unpack(hi.value().bytes[1]).high_range);
  EXPECT_EQ(frameBytes(hi.value()), (Bytes{0x01, 0xD2, '1', '2', '3', '5', 0x17}));
  const auto edge = encodeReading(99.98, 0, Settings{});  // rounds to 100.00: needs the high range
  ASSERT_TRUE(edge);
  EXPECT_EQ(frameBytes(edge.value()), (Bytes{0x01, 0xD2, '1', '0', '0', '0', 0x17}));
}

TEST(CygnusEncoder, InchReadings) {
  const auto f = encodeReading(0.748 * 25.4, 1, Settings{true, Units::kInch, true, true});
  ASSERT_TRUE(f);
  EXPECT_EQ(frameBytes(f.value()), (Bytes{0x01, 0xE6, ' ', '7', '4', '8', 0x17}));
  const auto lo_res = encodeReading(0.748 * 25.4, 1, Settings{false, Units::kInch, true, true});
  ASSERT_TRUE(lo_res);
  EXPECT_EQ(std::string(lo_res.value().bytes.begin() + 2, lo_res.value().bytes.begin() + 6), " 750");  // 0.005 in steps
  const auto hi = encodeReading(12.5 * 25.4, 0, Settings{true, Units::kInch, true, true});
  ASSERT_TRUE(hi);
  EXPECT_EQ(frameBytes(hi.value()), (Bytes{0x01, 0xF2, '1', '2', '5', '0', 0x17}));
}

TEST(CygnusEncoder, RefusesWhatTheGaugeCannotSend) {
  for (const double bad : {double(NAN), double(INFINITY), -double(INFINITY), -1.0, 0.0, 0.02, 1000.0, 1e9}) {
    const auto f = encodeReading(bad, 0, Settings{});
    EXPECT_FALSE(f) << bad;
    EXPECT_FALSE(f.error().empty());
  }
  EXPECT_FALSE(encodeReading(100.0 * 25.4, 0, Settings{true, Units::kInch, true, true}));  // > 99.99 in
  EXPECT_FALSE(encodeReading(19.0, 4, Settings{}));
  EXPECT_TRUE(encodeReading(999.9, 0, Settings{}));
}

TEST(CygnusEncoder, RoundTripsThroughTheParserForEverySetting) {
  for (const bool hi : {true, false}) {
    for (const Units u : {Units::kMillimetre, Units::kInch}) {
      const Settings s{hi, u, true, true};
      for (double v = 0.1; v < 900.0; v *= 1.013) {
        const auto f = encodeReading(v, 2, s);
        if (!f) {
          EXPECT_EQ(u, Units::kInch) << "mm values up to 999.9 are representable: " << v;
          continue;
        }
        const auto packets = parse(frameBytes(f.value()));
        ASSERT_EQ(packets.size(), 1u) << v;
        const GaugePacket &p = packets[0];
        EXPECT_TRUE(p.reading);
        EXPECT_EQ(p.echo_count, 2);
        EXPECT_EQ(p.units, u);
        // Within half a step of the range's last digit (the step is the resolution or coarser).
        const Status st = Status::unpack(p.raw_status);
        const double last_digit = std::pow(10.0, -decimals(st)) * (u == Units::kInch ? 25.4 : 1.0);
        const double step = std::max(p.resolution_mm, last_digit);
        EXPECT_LE(std::abs(p.thickness_mm - v), 0.5 * step + 1e-9) << v;
        // Encoding what was decoded gives the same bytes: the quantisation is a fixed point.
        const auto again = encodeReading(p.thickness_mm, 2, s);
        ASSERT_TRUE(again);
        EXPECT_EQ(frameBytes(again.value()), frameBytes(f.value())) << v;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Status byte

TEST(CygnusStatus, PackUnpackRoundTripsEveryByte) {
  for (int b = 0; b < 256; ++b) EXPECT_EQ(Status::unpack(static_cast<uint8_t>(b)).pack(), b);
}

TEST(CygnusStatus, DecimalPointFollowsUnitsResolutionAndRange) {
  struct Case {
    uint8_t status;
    double mm;
  } cases[] = {
      {0xC2, 12.34},          // mm, high res, low range: xx.xx
      {0xD2, 123.4},          // mm, high res, high range: xxx.x
      {0x82, 123.4},          // mm, low res, low range: xxx.x
      {0x92, 123.4},          // mm, low res, high range: xxx.x
      {0xE2, 1.234 * 25.4},   // inch, high res, low range: x.xxx
      {0xF2, 12.34 * 25.4},   // inch, high res, high range: xx.xx
      {0xA2, 1.234 * 25.4},   // inch, low res, low range
      {0xB2, 12.34 * 25.4},   // inch, low res, high range
  };
  for (const Case &c : cases) {
    const auto p = parse(readingFrame(c.status, "1234"));
    ASSERT_EQ(p.size(), 1u);
    EXPECT_NEAR(p[0].thickness_mm, c.mm, 1e-9) << std::hex << int(c.status);
  }
}

TEST(CygnusStatus, EveryStatusByteDecodesOrIsRejected) {
  for (const bool accept_mark1 : {false, true}) {
    for (int b = 0; b < 256; ++b) {
      const auto status = static_cast<uint8_t>(b);
      Parser::Options o;
      o.accept_mark1 = accept_mark1;
      Parser parser(o);
      const Bytes frame = (b & 1) ? noReadingFrame(status) : readingFrame(status, "1234");
      const auto p = parse(parser, frame);
      const Status s = Status::unpack(status);
      if (status == kSoh || status == kEtb || (!s.mark2 && !accept_mark1)) {
        EXPECT_TRUE(p.empty()) << b;
        EXPECT_GE(parser.counters().errors(), 1u) << b;
        continue;
      }
      ASSERT_EQ(p.size(), 1u) << b;
      EXPECT_EQ(parser.counters().errors(), 0u) << b;
      EXPECT_EQ(p[0].raw_status, status);
      EXPECT_EQ(p[0].reading, !s.no_reading);
      EXPECT_EQ(p[0].echo_count, (b >> 2) & 3);
      EXPECT_EQ(p[0].units, (b & 0x20) ? Units::kInch : Units::kMillimetre);
      const double res = (b & 0x20) ? ((b & 0x40) ? 0.002 : 0.005) * 25.4 : ((b & 0x40) ? 0.05 : 0.1);
      EXPECT_DOUBLE_EQ(p[0].resolution_mm, res);
      EXPECT_EQ(p[0].reference_velocity, 6400.0);
      if (s.no_reading) {
        EXPECT_TRUE(std::isnan(p[0].thickness_mm));
        EXPECT_TRUE(std::isnan(p[0].value));
      } else {
        EXPECT_NEAR(p[0].value, 1234.0 / std::pow(10.0, decimals(s)), 1e-12);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Byte-stream corpus

TEST(CygnusCorpus, GoodPacketsSplitAtEveryOffset) {
  size_t frames = 0;
  const Bytes stream = referenceStream(frames);
  ASSERT_GT(frames, 20u);
  const auto whole = parse(stream);
  ASSERT_EQ(whole.size(), frames);
  // Two chunks, split at every offset; then three chunks at every pair of offsets.
  for (size_t k = 0; k <= stream.size(); ++k) {
    Parser p;
    std::vector<GaugePacket> out;
    p.feed({stream.data(), k}, 0, out);
    p.feed({stream.data() + k, stream.size() - k}, 0, out);
    ASSERT_TRUE(same_packets(out, whole)) << "split at " << k;
    EXPECT_EQ(p.counters().errors(), 0u);
  }
  for (size_t i = 0; i <= stream.size(); i += 3) {
    for (size_t j = i; j <= stream.size(); ++j) {
      Parser p;
      std::vector<GaugePacket> out;
      p.feed({stream.data(), i}, 0, out);
      p.feed({stream.data() + i, j - i}, 0, out);
      p.feed({stream.data() + j, stream.size() - j}, 0, out);
      ASSERT_TRUE(same_packets(out, whole)) << "split at " << i << ", " << j;
    }
  }
  Parser bytewise;
  std::vector<GaugePacket> out;
  for (const uint8_t b : stream) bytewise.feed({&b, 1}, 0, out);
  EXPECT_TRUE(same_packets(out, whole));
  EXPECT_EQ(bytewise.counters().packets, frames);
  EXPECT_EQ(bytewise.counters().bytes, stream.size());
}

TEST(CygnusCorpus, NoiseBetweenPacketsIsSkippedAndCounted) {
  size_t frames = 0;
  const Bytes clean = referenceStream(frames);
  const auto want = parse(clean);
  const Bytes noise{0x00, 0xFF, 'A', '5', ' ', '\r', '\n', 0x17, 0x80, 0xC2};
  Bytes noisy = noise;  // noise before the first packet too
  size_t noise_bytes = noise.size();
  for (size_t i = 0; i < clean.size(); ++i) {
    noisy.push_back(clean[i]);
    if (clean[i] == kEtb) {
      const size_t n = 1 + i % noise.size();
      noisy.insert(noisy.end(), noise.begin(), noise.begin() + static_cast<long>(n));
      noise_bytes += n;
    }
  }
  Parser p;
  EXPECT_TRUE(same_packets(parse(p, noisy), want));
  EXPECT_EQ(p.counters().skipped_bytes, noise_bytes);
  EXPECT_EQ(p.counters().bad_frames, 0u);
}

TEST(CygnusCorpus, WrongTerminatorDropsTheFrame) {
  const Bytes good = readingFrame(kHiMmRemote, "1900");
  for (const uint8_t t : {uint8_t{0x00}, uint8_t{0x18}, uint8_t{'0'}, uint8_t{' '}, uint8_t{0xFF}, uint8_t{0x03}}) {
    Parser p;
    Bytes bad = readingFrame(kHiMmRemote, "2000");
    bad.back() = t;
    const auto out = parse(p, cat({bad, good}));
    ASSERT_EQ(out.size(), 1u) << int(t);
    EXPECT_DOUBLE_EQ(out[0].thickness_mm, 19.0);
    EXPECT_EQ(p.counters().bad_frames, 1u);
    EXPECT_EQ(p.frameErrors(FrameError::kWrongTerminator), 1u);
    EXPECT_STREQ(p.lastError(), "wrong terminator");
  }
  // A no-reading frame with a wrong terminator, and a reading frame one digit too long.
  Parser p;
  EXPECT_TRUE(same_packets(parse(p, cat({Bytes{kSoh, 0xC3, 0x00}, readingFrame(kHiMmRemote, "19000"), good})),
                           parse(good)));
  EXPECT_EQ(p.frameErrors(FrameError::kWrongTerminator), 2u);
}

TEST(CygnusCorpus, NoReadingPackets) {
  Parser p;
  const auto out = parse(p, cat({noReadingFrame(0xC3), noReadingFrame(0xCF), noReadingFrame(0xE1)}));
  ASSERT_EQ(out.size(), 3u);
  for (const GaugePacket &g : out) {
    EXPECT_FALSE(g.reading);
    EXPECT_TRUE(std::isnan(g.thickness_mm));
  }
  EXPECT_EQ(out[1].echo_count, 3);
  EXPECT_EQ(out[2].units, Units::kInch);
  EXPECT_EQ(p.counters().no_readings, 3u);
  EXPECT_EQ(p.counters().readings, 0u);
}

TEST(CygnusCorpus, DigitsWithLeadingSpaces) {
  struct Case {
    const char *digits;
    double mm;  // NaN: rejected
    FrameError why;
  } cases[] = {
      {"1900", 19.0, FrameError::kCount},  {" 500", 5.0, FrameError::kCount},
      {"  50", 0.5, FrameError::kCount},   {"   5", 0.05, FrameError::kCount},
      {"0005", 0.05, FrameError::kCount},  {"    ", NAN, FrameError::kBlankDigits},
      {"1 00", NAN, FrameError::kBadDigit}, {" 5 0", NAN, FrameError::kBadDigit},
      {"500 ", NAN, FrameError::kBadDigit}, {"0000", NAN, FrameError::kZeroValue},
      {"   0", NAN, FrameError::kZeroValue}, {" 000", NAN, FrameError::kZeroValue},
  };
  for (const Case &c : cases) {
    Parser p;
    const auto out = parse(p, readingFrame(kHiMmRemote, c.digits));
    if (std::isnan(c.mm)) {
      EXPECT_TRUE(out.empty()) << c.digits;
      EXPECT_EQ(p.frameErrors(c.why), 1u) << c.digits;
    } else {
      ASSERT_EQ(out.size(), 1u) << c.digits;
      EXPECT_NEAR(out[0].thickness_mm, c.mm, 1e-12) << c.digits;
    }
  }
}

TEST(CygnusCorpus, NonDigitGarbageInsideAFrame) {
  const Bytes good = readingFrame(kHiMmRemote, "1900");
  for (const std::string &digits : std::vector<std::string>{"19a0", "1.90", "-190", "19\x7f" "0", std::string("19\0" "0", 4), "19\xff" "0", "+190"}) {
    Parser p;
    const auto out = parse(p, cat({readingFrame(kHiMmRemote, digits), good}));
    ASSERT_EQ(out.size(), 1u);
    EXPECT_DOUBLE_EQ(out[0].thickness_mm, 19.0);
    EXPECT_EQ(p.frameErrors(FrameError::kBadDigit), 1u);
  }
}

TEST(CygnusCorpus, SohInsideABrokenFrameStartsTheNextOne) {
  Parser p;
  const Bytes broken{kSoh, kHiMmRemote, '1', '9'};
  auto out = parse(p, cat({broken, readingFrame(kHiMmRemote, "2000")}));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].thickness_mm, 20.0);
  EXPECT_EQ(p.frameErrors(FrameError::kTruncated), 1u);
  // SOH in every position of a frame, each followed by a good frame.
  for (size_t pos = 1; pos < 7; ++pos) {
    Parser q;
    Bytes f = readingFrame(kHiMmRemote, "2000");
    f.resize(pos);
    out = parse(q, cat({f, Bytes{kSoh, kSoh}, readingFrame(kHiMmRemote, "1900")}));
    ASSERT_EQ(out.size(), 1u) << pos;
    EXPECT_DOUBLE_EQ(out[0].thickness_mm, 19.0);
    EXPECT_EQ(q.counters().bad_frames, 3u) << pos;  // the partial frame and the two lone SOHs
  }
}

TEST(CygnusCorpus, FrameShapeMustMatchTheStatus) {
  const Bytes good = readingFrame(kHiMmRemote, "1900");
  struct Case {
    Bytes bad;
    FrameError why;
  } cases[] = {
      {{kSoh, kHiMmRemote, kEtb}, FrameError::kMissingDigits},        // reading status, 3 bytes
      {{kSoh, kHiMmRemote, '1', '9', kEtb}, FrameError::kMissingDigits},  // short reading
      {readingFrame(0xC3, "1900"), FrameError::kUnexpectedDigits},  // no-reading status, 7 bytes
      {{kSoh, kEtb, kEtb}, FrameError::kBadStatus},
      {readingFrame(0x42, "1900"), FrameError::kMark1Status},
  };
  for (const Case &c : cases) {
    Parser p;
    const auto out = parse(p, cat({c.bad, good}));
    ASSERT_EQ(out.size(), 1u);
    EXPECT_DOUBLE_EQ(out[0].thickness_mm, 19.0);
    EXPECT_EQ(p.frameErrors(c.why), 1u) << toString(c.why);
  }
}

TEST(CygnusCorpus, APartialFrameTimesOut) {
  const Bytes f = readingFrame(kHiMmRemote, "1900");
  const Bytes head(f.begin(), f.begin() + 4), tail(f.begin() + 4, f.end());
  {
    Parser p;  // rest within the timeout: one frame
    parse(p, head, 0);
    EXPECT_EQ(parse(p, tail, 90000).size(), 1u);
  }
  {
    Parser p;  // rest after the timeout: dropped, the tail is skipped
    parse(p, head, 0);
    EXPECT_TRUE(parse(p, tail, 150000).empty());
    EXPECT_EQ(p.frameErrors(FrameError::kTimeout), 1u);
    EXPECT_EQ(p.counters().skipped_bytes, tail.size());
    EXPECT_EQ(parse(p, f, 160000).size(), 1u);  // and the next frame is whole again
  }
  {
    Parser::Options o;
    o.common.frame_timeout_us = 0;  // off
    Parser p(o);
    parse(p, head, 0);
    EXPECT_EQ(parse(p, tail, 10000000).size(), 1u);
  }
}

TEST(CygnusCorpus, ResetDropsAPartialFrame) {
  Parser p;
  const Bytes f = readingFrame(kHiMmRemote, "1900");
  parse(p, Bytes(f.begin(), f.begin() + 4));
  p.reset();
  EXPECT_TRUE(parse(p, Bytes(f.begin() + 4, f.end())).empty());
  EXPECT_EQ(parse(p, f).size(), 1u);
}

// ---------------------------------------------------------------------------------------------
// Properties (seeded)

// Garbage that contains no ETB cannot complete a frame, and every SOH restarts one: whatever the
// garbage and however the stream is chunked, exactly the packets that were sent come out.
TEST(CygnusProperty, GarbageBetweenPacketsNeverForgesOrLosesAPacket) {
  std::mt19937_64 rng(42);
  Bytes stream;
  std::vector<GaugePacket> sent;
  for (int i = 0; i < 20000; ++i) {
    const int kind = static_cast<int>(rng() % 4);
    const Settings s{(rng() & 1) != 0, (rng() % 4 == 0) ? Units::kInch : Units::kMillimetre, true, true};
    Frame f;
    if (kind == 0) {
      f = encodeNoReading(s, static_cast<uint8_t>(rng() % 4));
    } else {
      const double mm = 0.5 + static_cast<double>(rng() % 100000) * 0.002;
      f = encodeReading(mm, static_cast<uint8_t>(rng() % 4), s).value();
    }
    const Bytes b = frameBytes(f);
    const auto p = parse(b);
    ASSERT_EQ(p.size(), 1u);
    sent.push_back(p[0]);
    stream.insert(stream.end(), b.begin(), b.end());
    for (int g = static_cast<int>(rng() % 12); g > 0; --g) {
      uint8_t byte;
      do byte = static_cast<uint8_t>(rng()); while (byte == kEtb);
      stream.push_back(byte);
    }
  }
  Parser p;
  std::vector<GaugePacket> out;
  for (size_t at = 0; at < stream.size();) {
    const size_t n = std::min<size_t>(1 + rng() % 40, stream.size() - at);
    p.feed({stream.data() + at, n}, 0, out);
    at += n;
  }
  EXPECT_TRUE(same_packets(out, sent));
  EXPECT_GT(p.counters().errors(), 0u);
}

TEST(CygnusProperty, RandomBytesNeverCrashAndCountersAddUp) {
  std::mt19937_64 rng(7);
  Parser p;
  std::vector<GaugePacket> out;
  Bytes chunk(4096);
  uint64_t fed = 0;
  for (int i = 0; i < 1000; ++i) {
    for (uint8_t &b : chunk) {
      // Biased towards the bytes that matter, so that many frames start and some complete.
      const auto r = rng() % 16;
      b = r == 0 ? kSoh : r == 1 ? kEtb : r == 2 ? 0xC2 : r < 8 ? static_cast<uint8_t>('0' + rng() % 10) : static_cast<uint8_t>(rng());
    }
    p.feed(chunk, static_cast<uint64_t>(i) * 1000, out);
    fed += chunk.size();
  }
  const ParserCounters &c = p.counters();
  EXPECT_EQ(c.bytes, fed);
  EXPECT_EQ(c.packets, c.readings + c.no_readings);
  EXPECT_EQ(c.packets, out.size());
  EXPECT_GT(c.packets, 0u);
  EXPECT_GT(c.bad_frames, 0u);
  for (const GaugePacket &g : out) {
    EXPECT_LE(g.echo_count, 3);
    if (g.reading) {
      EXPECT_TRUE(std::isfinite(g.thickness_mm));
      EXPECT_GE(g.thickness_mm, 0.0);
      EXPECT_LE(g.thickness_mm, 9999.0 * 25.4 / 100.0);
    }
  }
}

TEST(GaugeProtocol, MakeParserByName) {
  auto p = makeParser("cygnus");
  ASSERT_TRUE(p) << p.error();
  EXPECT_STREQ(p.value()->name(), "cygnus");
  auto bad = makeParser("tritex");
  EXPECT_FALSE(bad);
  EXPECT_NE(bad.error().find("known: cygnus"), std::string::npos);
}

}  // namespace
