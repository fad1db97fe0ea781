// Functional tests: the echometer driver on the real bus in lockstep, reading a real pseudo-terminal
// that the test writes exact gauge bytes into. Scaling by ECHO_VEL, no-readings, inches, packets
// split across polls and the frame timeout, garbage, a missing / vanishing / wrong device, the
// poll and baud parameters, and bad start options.
#include "Echometer.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "echometer/CygnusProtocol.hpp"
#include "echometer/PseudoTerminal.hpp"
#include "support/FunctionalTest.hpp"

using namespace omnindt;
using namespace time_literals;
namespace cyg = omnindt::echometer::cygnus;
namespace fs = std::filesystem;

namespace {

using Bytes = std::vector<uint8_t>;

Bytes reading(double raw_mm, uint8_t echoes = 3, cyg::Settings s = {}) {
  const cyg::Frame f = cyg::encodeReading(raw_mm, echoes, s).value();
  return Bytes(f.span().begin(), f.span().end());
}

class EchometerDriver : public test::FunctionalTest {
 protected:
  void SetUp() override {
    FunctionalTest::SetUp();
    // sub_ was made with the fixture, before the bus reset above: subscribed again, it starts
    // from the cleared node's generation, not the last test's (whose samples it would wait out).
    sub_.unsubscribe();
    sub_.subscribe();
    char tmpl[] = "/tmp/omnindt-echometer-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    device_ = (dir_ / "gauge").string();
  }
  void TearDown() override {
    module_.reset();
    pty_.reset();
    fs::remove_all(dir_);
    FunctionalTest::TearDown();
  }
  void plug() {
    auto p = echometer::PseudoTerminal::create(device_);
    ASSERT_TRUE(p) << p.error();
    pty_ = std::move(p).value();
  }
  omnindt::Status start(std::vector<std::string> extra = {}) {
    platform::Args args{"echometer", "start", "-d", device_};
    args.insert(args.end(), extra.begin(), extra.end());
    std::string error;
    module_ = Echometer::create(shell_, args, error);
    return module_ != nullptr ? omnindt::Status::success() : omnindt::Status::failure(error);
  }
  void write(const Bytes &b) { ASSERT_TRUE(pty_->write(b, true).delivered); }
  // Advances 10 ms steps until a new sample arrives (or `timeout`); false if none did.
  bool next_sample(thickness_sample_s &s, hrt_abstime timeout = 100_ms) {
    for (hrt_abstime t = 0; t <= timeout; t += 10_ms) {
      if (sub_.update(&s)) return true;
      advance(10_ms);
    }
    return sub_.update(&s);
  }
  std::string status() {
    std::ostringstream out;
    module_->print_status(out);
    return out.str();
  }

  fs::path dir_;
  std::string device_;
  std::unique_ptr<echometer::PseudoTerminal> pty_;
  std::ostringstream shell_out_;
  platform::Shell shell_{shell_out_};
  std::unique_ptr<Echometer> module_;
  uORB::Subscription sub_{ORB_ID(thickness_sample)};
};

TEST_F(EchometerDriver, PublishesEachPacketScaledToTheMaterialVelocity) {
  plug();
  ASSERT_TRUE(start());
  advance(20_ms);
  write(reading(19.0 * 6400.0 / 5920.0));  // the gauge shows 20.55 mm for 19 mm of steel
  const hrt_abstime written = hrt_absolute_time();
  thickness_sample_s s{};
  ASSERT_TRUE(next_sample(s));
  EXPECT_TRUE(s.valid);
  EXPECT_FLOAT_EQ(s.thickness_raw, 20.55f);
  EXPECT_NEAR(s.thickness, 20.55 * 5920.0 / 6400.0, 1e-5);
  EXPECT_FLOAT_EQ(s.velocity, 5920.0f);
  EXPECT_FLOAT_EQ(s.resolution, 0.05f);
  EXPECT_EQ(s.echo_count, 3);
  EXPECT_EQ(s.raw_status, 0xCE);
  EXPECT_EQ(s.packet_count, 1u);
  EXPECT_EQ(s.error_count, 0u);
  EXPECT_GT(s.timestamp_sample, written);
  EXPECT_LE(s.timestamp_sample, written + 10_ms);  // read at the next poll
}

TEST_F(EchometerDriver, VelocityParameterChangesTheScale) {
  plug();
  ASSERT_TRUE(start());
  for (const double v : {6400.0, 3000.0, 11000.0}) {
    set_param("ECHO_VEL", v);
    advance(200_ms);  // parameter_update is read at most every 100 ms
    write(reading(20.0));
    thickness_sample_s s{};
    ASSERT_TRUE(next_sample(s));
    EXPECT_NEAR(s.thickness, 20.0 * v / 6400.0, 1e-4) << v;
    EXPECT_FLOAT_EQ(s.velocity, static_cast<float>(v));
  }
}

TEST_F(EchometerDriver, NoReadingAndInchPacketsAreNotValid) {
  plug();
  ASSERT_TRUE(start());
  const cyg::Frame none = cyg::encodeNoReading(cyg::Settings{});
  write(Bytes(none.span().begin(), none.span().end()));
  thickness_sample_s s{};
  ASSERT_TRUE(next_sample(s));
  EXPECT_FALSE(s.valid);
  EXPECT_TRUE(std::isnan(s.thickness));
  EXPECT_TRUE(std::isnan(s.thickness_raw));
  EXPECT_EQ(s.no_reading_count, 1u);
  write(reading(0.748 * 25.4, 2, cyg::Settings{true, echometer::Units::kInch, true, true}));
  ASSERT_TRUE(next_sample(s));
  EXPECT_FALSE(s.valid);
  EXPECT_TRUE(std::isnan(s.thickness));
  EXPECT_NEAR(s.thickness_raw, 0.748 * 25.4, 1e-4);  // the reading, converted to mm
  EXPECT_EQ(s.packet_count, 2u);
  EXPECT_NE(status().find("inches"), std::string::npos);
}

TEST_F(EchometerDriver, APacketSplitAcrossPollsIsJoinedUnlessTheGapIsTooLong) {
  plug();
  ASSERT_TRUE(start());
  const Bytes f = reading(20.0);
  const Bytes head(f.begin(), f.begin() + 3), tail(f.begin() + 3, f.end());
  thickness_sample_s s{};
  write(head);
  advance(30_ms);
  write(tail);
  ASSERT_TRUE(next_sample(s));
  EXPECT_FLOAT_EQ(s.thickness_raw, 20.0f);
  EXPECT_EQ(s.error_count, 0u);
  write(head);
  advance(150_ms);  // longer than ECHO_GAP_MS (100)
  write(tail);
  EXPECT_FALSE(next_sample(s));
  EXPECT_EQ(module_->counters().bad_frames, 1u);
  set_param("ECHO_GAP_MS", 0);  // check off: the halves are joined whatever the gap
  advance(200_ms);
  write(head);
  advance(500_ms);
  write(tail);
  ASSERT_TRUE(next_sample(s));
  EXPECT_EQ(s.packet_count, 2u);
}

TEST_F(EchometerDriver, GarbageIsCountedAndNeverPublished) {
  plug();
  ASSERT_TRUE(start());
  Bytes garbage;
  uint32_t x = 12345;
  for (int i = 0; i < 300; ++i) {
    x = x * 1103515245u + 12345u;
    const auto b = static_cast<uint8_t>(x >> 24);
    garbage.push_back(b == cyg::kEtb ? 0x00 : b);  // no ETB: garbage alone cannot complete a frame
  }
  write(garbage);
  thickness_sample_s s{};
  EXPECT_FALSE(next_sample(s, 500_ms));
  const uint64_t errors = module_->counters().errors();
  EXPECT_GT(errors, 0u);
  write(reading(20.0));
  ASSERT_TRUE(next_sample(s));
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.packet_count, 1u);
  EXPECT_GE(s.error_count, errors);
  EXPECT_NE(status().find("errors"), std::string::npos);
}

TEST_F(EchometerDriver, AMissingDeviceIsRetriedUntilItAppears) {
  ASSERT_TRUE(start());  // nothing at the path yet: starts anyway, closed
  EXPECT_FALSE(module_->isOpen());
  EXPECT_NE(status().find("No such file"), std::string::npos) << status();
  advance(2500_ms);
  const uint64_t failed = module_->deviceErrors();
  EXPECT_GE(failed, 3u);  // at start, 1 s, 2 s
  plug();
  advance(1000_ms);
  EXPECT_TRUE(module_->isOpen());
  write(reading(20.0));
  thickness_sample_s s{};
  EXPECT_TRUE(next_sample(s));
}

TEST_F(EchometerDriver, AVanishedDeviceIsReportedAndReopened) {
  plug();
  ASSERT_TRUE(start());
  write(reading(20.0));
  thickness_sample_s s{};
  ASSERT_TRUE(next_sample(s));
  pty_.reset();  // unplugged
  advance(20_ms);
  EXPECT_FALSE(module_->isOpen());
  EXPECT_EQ(module_->deviceErrors(), 1u);
  EXPECT_NE(status().find("hang-up"), std::string::npos) << status();
  plug();
  advance(1100_ms);
  EXPECT_TRUE(module_->isOpen());
  write(reading(21.0));
  ASSERT_TRUE(next_sample(s));
  EXPECT_FLOAT_EQ(s.thickness_raw, 21.0f);
  EXPECT_EQ(s.packet_count, 2u);
}

TEST_F(EchometerDriver, SomethingThatIsNotASerialPortIsReportedNotFatal) {
  std::ofstream(device_) << "not a tty";
  ASSERT_TRUE(start());
  advance(1500_ms);
  EXPECT_FALSE(module_->isOpen());
  EXPECT_NE(status().find("not a serial device"), std::string::npos) << status();
}

TEST_F(EchometerDriver, BadStartOptionsAreRefused) {
  omnindt::Status started = start({"-b", "1234"});
  EXPECT_FALSE(started);
  EXPECT_NE(started.error().find("not supported"), std::string::npos) << started.error();
  EXPECT_FALSE(start({"-b", "fast"}));
  started = start({"-p", "tritex"});
  EXPECT_FALSE(started);
  EXPECT_NE(started.error().find("known: cygnus"), std::string::npos) << started.error();
  EXPECT_FALSE(start({"-x"}));
  EXPECT_FALSE(start({"-d"}));
  set_param("ECHO_BAUD", 3000);  // in the parameter's range, not a line speed
  started = start({});
  EXPECT_FALSE(started);
  EXPECT_NE(started.error().find("ECHO_BAUD"), std::string::npos) << started.error();
  started = start({"-b", "2400"});
  EXPECT_TRUE(started) << started.error();  // -b wins over the parameter
}

TEST_F(EchometerDriver, PollPeriodParameterBoundsTheLatency) {
  plug();
  set_param("ECHO_POLL_MS", 50);
  ASSERT_TRUE(start());
  advance(1_ms);  // just after a poll
  write(reading(20.0));
  const hrt_abstime written = hrt_absolute_time();
  thickness_sample_s s{};
  advance(40_ms);
  EXPECT_FALSE(sub_.update(&s));
  advance(10_ms);
  ASSERT_TRUE(sub_.update(&s));
  EXPECT_LE(s.timestamp_sample - written, 50_ms);
}

TEST_F(EchometerDriver, BaudParameterReachesTheOpenPort) {
  plug();
  ASSERT_TRUE(start());
  auto line_speed = [this] {
    termios t{};
    const int fd = ::open(pty_->slavePath().c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK);
    EXPECT_GE(fd, 0);
    tcgetattr(fd, &t);
    ::close(fd);
    return cfgetispeed(&t);
  };
  EXPECT_EQ(line_speed(), B2400);
  set_param("ECHO_BAUD", 19200);
  advance(200_ms);
  EXPECT_EQ(line_speed(), B19200);
  EXPECT_NE(status().find("19200 baud"), std::string::npos);
}

}  // namespace
