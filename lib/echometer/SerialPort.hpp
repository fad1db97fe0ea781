#pragma once
// A serial device opened as a transmit-only gauge needs it: raw 8N1, no flow control, modem lines
// ignored (CLOCAL), read-only, non-blocking (VMIN 1, VTIME 0, O_NONBLOCK: read() returns EAGAIN
// when there is nothing, 0 only on hang-up), so polling it never stalls a work queue. The same
// code opens a USB/RS-422 adapter on the vehicle and the slave side of a pseudo-terminal in SITL.
// Limits: no exclusive lock (TIOCEXCL) and no input flush at open (stale bytes are resynchronised
// by the parser); the baud rate must be one of baudSupported().

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "echometer/GaugeProtocol.hpp"

namespace omnindt::echometer {

class SerialPort {
 public:
  enum class ReadStatus : uint8_t {
    kData,     // `bytes` bytes read (the buffer may not have held everything)
    kNoData,   // nothing available now
    kHangUp,   // the device went away (end of file, EIO, the other side of a pty closed)
    kError,    // another read error (errno text in `error`)
  };
  struct ReadResult {
    ReadStatus status{ReadStatus::kNoData};
    size_t bytes{0};
    std::string error{};
  };

  static Expected<SerialPort> open(const std::string &path, int baud);
  static bool baudSupported(int baud);

  SerialPort(SerialPort &&other) noexcept;
  SerialPort &operator=(SerialPort &&other) noexcept;
  SerialPort(const SerialPort &) = delete;
  SerialPort &operator=(const SerialPort &) = delete;
  ~SerialPort();

  // Reads what is available now into `buffer`; never blocks.
  ReadResult read(std::span<uint8_t> buffer);
  // Changes the line speed of the open port.
  Status setBaud(int baud);

  const std::string &path() const { return path_; }
  int baud() const { return baud_; }
  int fd() const { return fd_; }

 private:
  SerialPort(int fd, std::string path, int baud) : fd_(fd), path_(std::move(path)), baud_(baud) {}
  void close();

  int fd_{-1};
  std::string path_;
  int baud_{0};
};

}  // namespace omnindt::echometer
