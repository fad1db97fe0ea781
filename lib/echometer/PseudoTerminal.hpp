#pragma once
// The master side of a pseudo-terminal that plays a serial device (SITL): bytes written here come
// out of the slave, which a driver opens with SerialPort exactly like a real port. The slave's
// name (/dev/pts/N) changes every run, so a symbolic link at a chosen path points to it.
//
// Lockstep: the kernel moves bytes from master to slave asynchronously (a work queue flushes the
// pty buffer into the slave's line discipline), so a read right after a write may see nothing,
// and how soon it sees them depends on the machine. write(..., wait_delivery) returns only once
// the bytes are readable on the slave (FIONREAD on a slave descriptor this class holds and never
// reads), which makes "written in one virtual step, read in the next" hold on any machine.
// Limits: Linux ptys; the link is refused over anything that is not already a symbolic link.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "echometer/GaugeProtocol.hpp"

namespace omnindt::echometer {

class PseudoTerminal {
 public:
  struct WriteResult {
    size_t written{0};       // bytes the pty accepted (fewer when its buffer is full)
    bool delivered{true};    // with wait_delivery: the bytes became readable before the timeout
    std::string error{};     // a write error; empty otherwise
  };

  // Opens a pty (raw, so SOH/ETB/XON bytes pass untouched) and links `link_path` to its slave;
  // an empty link_path makes no link.
  static Expected<std::unique_ptr<PseudoTerminal>> create(const std::string &link_path);
  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal &) = delete;
  PseudoTerminal &operator=(const PseudoTerminal &) = delete;

  WriteResult write(std::span<const uint8_t> bytes, bool wait_delivery, int timeout_ms = 200);
  // Bytes written and not yet read by whoever holds the slave (-1 if unknown).
  int pending() const;

  const std::string &slave_path() const { return slave_path_; }
  const std::string &link_path() const { return link_path_; }

 private:
  PseudoTerminal(int master, int slave, std::string slave_path, std::string link_path)
      : master_(master), slave_(slave), slave_path_(std::move(slave_path)), link_path_(std::move(link_path)) {}

  int master_{-1};
  int slave_{-1};  // held open for FIONREAD and so that the line settings persist
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace omnindt::echometer
