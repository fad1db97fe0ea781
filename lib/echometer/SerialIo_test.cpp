// The serial port and the pseudo-terminal that plays a gauge: raw bytes pass unchanged, reads never
// block, a write that waits for delivery is readable at once (the lockstep guarantee), a vanished
// device reads as a hang-up, and bad paths, files and baud rates are refused with a reason.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <vector>

#include "echometer/PseudoTerminal.hpp"
#include "echometer/SerialPort.hpp"

using namespace omnindt::echometer;
using omnindt::Status;
namespace fs = std::filesystem;

namespace {

class SerialIo : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/omnindt-serial-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const char *leaf) const { return (dir_ / leaf).string(); }
  fs::path dir_;
};

TEST_F(SerialIo, EveryByteValuePassesUnchanged) {
  auto pty = PseudoTerminal::create(path("gauge"));
  ASSERT_TRUE(pty) << pty.error();
  auto port = SerialPort::open(path("gauge"), 2400);
  ASSERT_TRUE(port) << port.error();
  std::vector<uint8_t> all(256);
  std::iota(all.begin(), all.end(), 0);  // SOH, ETB, XON/XOFF, CR, NL, ^C, DEL, 0xFF ...
  const auto w = pty.value()->write(all, true);
  EXPECT_EQ(w.written, all.size());
  EXPECT_TRUE(w.delivered);
  std::vector<uint8_t> got(512);
  const auto r = port.value().read(got);
  ASSERT_EQ(r.status, SerialPort::ReadStatus::kData) << r.error;
  got.resize(r.bytes);
  EXPECT_EQ(got, all);
}

// What the SITL gauge relies on in lockstep: bytes written with wait_delivery are all readable by
// the very next non-blocking read, every time, however fast virtual time runs.
TEST_F(SerialIo, ADeliveredWriteIsReadableImmediately) {
  auto pty = PseudoTerminal::create(path("gauge"));
  ASSERT_TRUE(pty) << pty.error();
  auto port = SerialPort::open(path("gauge"), 2400);
  ASSERT_TRUE(port) << port.error();
  const std::array<uint8_t, 7> frame{0x01, 0xCE, '2', '0', '5', '5', 0x17};
  std::array<uint8_t, 64> buf{};
  for (int i = 0; i < 2000; ++i) {
    const auto w = pty.value()->write(frame, true);
    ASSERT_TRUE(w.delivered) << i;
    const auto r = port.value().read(buf);
    ASSERT_EQ(r.bytes, frame.size()) << "write " << i;
    ASSERT_EQ(pty.value()->pending(), 0);
  }
}

TEST_F(SerialIo, NothingToReadIsNotAHangUp) {
  auto pty = PseudoTerminal::create(path("gauge"));
  ASSERT_TRUE(pty);
  auto port = SerialPort::open(path("gauge"), 9600);
  ASSERT_TRUE(port);
  std::array<uint8_t, 16> buf{};
  for (int i = 0; i < 3; ++i) EXPECT_EQ(port.value().read(buf).status, SerialPort::ReadStatus::kNoData);
}

TEST_F(SerialIo, AVanishedDeviceReadsAsHangUpAndItsLinkIsGone) {
  auto pty = PseudoTerminal::create(path("gauge"));
  ASSERT_TRUE(pty);
  auto port = SerialPort::open(path("gauge"), 2400);
  ASSERT_TRUE(port);
  const std::array<uint8_t, 3> frame{0x01, 0xC3, 0x17};
  pty.value()->write(frame, true);
  pty.value().reset();
  EXPECT_FALSE(fs::exists(fs::symlink_status(path("gauge"))));
  std::array<uint8_t, 16> buf{};
  // Whatever arrived before the hang-up is still delivered, then the hang-up is reported.
  auto r = port.value().read(buf);
  if (r.status == SerialPort::ReadStatus::kData) r = port.value().read(buf);
  EXPECT_EQ(r.status, SerialPort::ReadStatus::kHangUp) << r.error;
  EXPECT_FALSE(r.error.empty());
  EXPECT_FALSE(SerialPort::open(path("gauge"), 2400));
}

TEST_F(SerialIo, BadPathsFilesAndBaudRatesAreRefused) {
  auto missing = SerialPort::open(path("nothing"), 2400);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("No such file"), std::string::npos) << missing.error();
  std::ofstream(path("file")) << "x";
  auto file = SerialPort::open(path("file"), 2400);
  ASSERT_FALSE(file);
  EXPECT_NE(file.error().find("not a serial device"), std::string::npos) << file.error();
  auto null = SerialPort::open("/dev/null", 2400);
  EXPECT_FALSE(null);
  auto pty = PseudoTerminal::create(path("gauge"));
  ASSERT_TRUE(pty);
  for (const int baud : {0, -1, 2401, 250000}) {
    auto p = SerialPort::open(path("gauge"), baud);
    ASSERT_FALSE(p) << baud;
    EXPECT_NE(p.error().find("not supported"), std::string::npos);
  }
  auto port = SerialPort::open(path("gauge"), 2400);
  ASSERT_TRUE(port);
  const Status accepted = port.value().setBaud(19200);
  EXPECT_TRUE(accepted) << accepted.error();
  EXPECT_EQ(port.value().baud(), 19200);
  const Status refused = port.value().setBaud(12345);
  EXPECT_FALSE(refused);
  EXPECT_NE(refused.error().find("not supported"), std::string::npos) << refused.error();
  EXPECT_EQ(port.value().baud(), 19200);
}

TEST_F(SerialIo, TheLinkReplacesAStaleLinkButNothingElse) {
  fs::create_symlink("/dev/pts/does-not-exist", path("stale"));
  auto pty = PseudoTerminal::create(path("stale"));
  ASSERT_TRUE(pty) << pty.error();
  EXPECT_EQ(fs::read_symlink(path("stale")).string(), pty.value()->slavePath());
  std::ofstream(path("precious")) << "data";
  auto refused = PseudoTerminal::create(path("precious"));
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("not a symbolic link"), std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(path("precious")));
  auto nolink = PseudoTerminal::create("");
  ASSERT_TRUE(nolink);
  EXPECT_TRUE(SerialPort::open(nolink.value()->slavePath(), 2400));
}

TEST_F(SerialIo, PendingCountsUnreadBytes) {
  auto pty = PseudoTerminal::create(path("gauge"));
  ASSERT_TRUE(pty);
  EXPECT_EQ(pty.value()->pending(), 0);
  const std::array<uint8_t, 7> frame{0x01, 0xCE, '2', '0', '5', '5', 0x17};
  for (int i = 0; i < 10; ++i) pty.value()->write(frame, true);
  EXPECT_EQ(pty.value()->pending(), 70);
  auto port = SerialPort::open(path("gauge"), 2400);
  ASSERT_TRUE(port);
  std::array<uint8_t, 32> small{};
  EXPECT_EQ(port.value().read(small).bytes, small.size());  // a full buffer stops the read
  EXPECT_EQ(pty.value()->pending(), 70 - 32);
}

}  // namespace
