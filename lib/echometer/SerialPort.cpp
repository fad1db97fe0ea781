#include "echometer/SerialPort.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace omnindt::echometer {

namespace {

speed_t speedConstant(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    default: return B0;
  }
}

std::string errnoText(const char *what) { return std::string(what) + ": " + std::strerror(errno); }

Status configureLine(int fd, int baud) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return Status::failure(errnoText("tcgetattr"));
  cfmakeraw(&t);                                   // no echo, no line editing, no CR/NL mapping, 8 bits
  t.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);
  t.c_cflag |= CS8 | CLOCAL | CREAD;               // 8N1, ignore modem lines
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);  // 0x11/0x13 are data, not flow control
  t.c_cc[VMIN] = 1;                                // with O_NONBLOCK: EAGAIN when empty, 0 = hang-up
  t.c_cc[VTIME] = 0;
  const speed_t speed = speedConstant(baud);
  if (cfsetispeed(&t, speed) != 0 || cfsetospeed(&t, speed) != 0) return Status::failure(errnoText("cfsetspeed"));
  if (tcsetattr(fd, TCSANOW, &t) != 0) return Status::failure(errnoText("tcsetattr"));  // TCSANOW: keep what arrived
  return Status::success();
}

}  // namespace

bool SerialPort::baudSupported(int baud) { return speedConstant(baud) != B0; }

Expected<SerialPort> SerialPort::open(const std::string &path, int baud) {
  using R = Expected<SerialPort>;
  if (!baudSupported(baud)) {
    return R::failure("baud " + std::to_string(baud) + " not supported (1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200)");
  }
  // O_NONBLOCK also keeps open() itself from waiting for carrier on a modem line.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return R::failure(errnoText(path.c_str()));
  if (!isatty(fd)) {
    ::close(fd);
    return R::failure(path + ": not a serial device (terminal)");
  }
  if (const Status configured = configureLine(fd, baud); !configured) {
    ::close(fd);
    return R::failure(path + ": " + configured.error());
  }
  return SerialPort(fd, path, baud);
}

SerialPort::SerialPort(SerialPort &&other) noexcept
    : fd_(std::exchange(other.fd_, -1)), path_(std::move(other.path_)), baud_(other.baud_) {}

SerialPort &SerialPort::operator=(SerialPort &&other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    baud_ = other.baud_;
  }
  return *this;
}

SerialPort::~SerialPort() { close(); }

void SerialPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

SerialPort::ReadResult SerialPort::read(std::span<uint8_t> buffer) {
  ReadResult r;
  while (r.bytes < buffer.size()) {
    const ssize_t n = ::read(fd_, buffer.data() + r.bytes, buffer.size() - r.bytes);
    if (n > 0) {
      r.bytes += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    // What arrived before the hang-up or error is still delivered; the next read reports it.
    if (r.bytes > 0) break;
    if (n == 0 || errno == EIO || errno == ENXIO || errno == ENODEV) {
      r.status = ReadStatus::kHangUp;
      r.error = n == 0 ? path_ + ": hang-up" : errnoText(path_.c_str());
    } else {
      r.status = ReadStatus::kError;
      r.error = errnoText(path_.c_str());
    }
    return r;
  }
  r.status = r.bytes > 0 ? ReadStatus::kData : ReadStatus::kNoData;
  return r;
}

Status SerialPort::setBaud(int baud) {
  if (!baudSupported(baud)) return Status::failure("baud " + std::to_string(baud) + " not supported");
  Status configured = configureLine(fd_, baud);
  if (configured) baud_ = baud;
  return configured;
}

}  // namespace omnindt::echometer
