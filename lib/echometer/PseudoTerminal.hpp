#pragma once
// The master side of a pseudo-terminal that plays a serial device (SITL): bytes written here come
// out of the slave, which a driver opens with SerialPort exactly like a real port. The slave's
// name (/dev/pts/N) changes every run, so a symbolic link at a chosen path points to it.
//
// Lockstep: the kernel moves bytes from master to slave in a work item (flush_to_ldisc), not in
// write(). Linux's n_tty read() and poll() first flush that work when they find nothing, so a read
// right after a write sees the bytes; write(..., wait_delivery) does not rely on that detail: it
// returns only once the bytes are counted in the slave's input queue (FIONREAD on a slave
// descriptor this class holds and never reads), and says so. Bytes written in one virtual step are
// then read by the driver's next non-blocking read, however fast virtual time runs.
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
    double wait_us{0.0};     // wall-clock time spent waiting for them
    std::string error{};     // a write error; empty otherwise
  };

  // Opens a pty (raw, so SOH/ETB/XON bytes pass untouched) and links `link_path` to its slave;
  // an empty link_path makes no link.
  static Expected<std::unique_ptr<PseudoTerminal>> create(const std::string &link_path);
  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal &) = delete;
  PseudoTerminal &operator=(const PseudoTerminal &) = delete;

  // Writes without blocking. wait_delivery: only while nobody reads the slave concurrently.
  WriteResult write(std::span<const uint8_t> bytes, bool wait_delivery, int timeout_ms = 200);
  // Bytes written and not yet read by whoever holds the slave (-1 if unknown).
  int pending() const;

  const std::string &slavePath() const { return slave_path_; }
  const std::string &linkPath() const { return link_path_; }

 private:
  PseudoTerminal(int master, int slave, std::string slave_path, std::string link_path)
      : master_(master), slave_(slave), slave_path_(std::move(slave_path)), link_path_(std::move(link_path)) {}

  int master_{-1};
  int slave_{-1};  // held open for FIONREAD and so that the line settings persist
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace omnindt::echometer
