#include "echometer/PseudoTerminal.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace omnindt::echometer {

namespace {

std::string errnoText(const std::string &what) { return what + ": " + std::strerror(errno); }

// Points link_path at target, replacing an existing symbolic link atomically (a stale one from a
// killed run) and refusing to replace anything else.
Status makeLink(const std::string &target, const std::string &link_path) {
  struct stat st{};
  if (lstat(link_path.c_str(), &st) == 0 && !S_ISLNK(st.st_mode)) {
    return Status::failure(link_path + " exists and is not a symbolic link; not replacing it");
  }
  const std::string tmp = link_path + ".tmp" + std::to_string(getpid());
  ::unlink(tmp.c_str());
  if (::symlink(target.c_str(), tmp.c_str()) != 0) return Status::failure(errnoText("symlink " + tmp));
  if (::rename(tmp.c_str(), link_path.c_str()) != 0) {
    const Status failed = Status::failure(errnoText("rename to " + link_path));
    ::unlink(tmp.c_str());
    return failed;
  }
  return Status::success();
}

}  // namespace

Expected<std::unique_ptr<PseudoTerminal>> PseudoTerminal::create(const std::string &link_path) {
  using R = Expected<std::unique_ptr<PseudoTerminal>>;
  const int master = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (master < 0) return R::failure(errnoText("posix_openpt"));
  char name[128];
  if (grantpt(master) != 0 || unlockpt(master) != 0 || ptsname_r(master, name, sizeof(name)) != 0) {
    const std::string e = errnoText("grantpt/unlockpt/ptsname");
    ::close(master);
    return R::failure(e);
  }
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  termios t{};
  if (slave < 0 || tcgetattr(slave, &t) != 0) {
    const std::string e = errnoText(name);
    if (slave >= 0) ::close(slave);
    ::close(master);
    return R::failure(e);
  }
  // Raw before the first byte: in canonical mode 0x17 (ETB) is the word-erase key and nothing is
  // readable before a newline; with echo on, the bytes would pile up on the master side.
  cfmakeraw(&t);
  if (tcsetattr(slave, TCSANOW, &t) != 0) {
    const std::string e = errnoText("tcsetattr");
    ::close(slave);
    ::close(master);
    return R::failure(e);
  }
  if (!link_path.empty()) {
    if (const Status linked = makeLink(name, link_path); !linked) {
      ::close(slave);
      ::close(master);
      return R::failure(linked.error());
    }
  }
  return std::unique_ptr<PseudoTerminal>(new PseudoTerminal(master, slave, name, link_path));
}

PseudoTerminal::~PseudoTerminal() {
  if (!link_path_.empty()) {
    // Only our own link: another instance may have replaced it since.
    char target[256];
    const ssize_t n = ::readlink(link_path_.c_str(), target, sizeof(target) - 1);
    if (n > 0 && slave_path_ == std::string(target, static_cast<size_t>(n))) ::unlink(link_path_.c_str());
  }
  ::close(slave_);
  ::close(master_);  // a driver holding the slave now reads end of file (hang-up)
}

int PseudoTerminal::pending() const {
  int n = 0;
  return ioctl(slave_, FIONREAD, &n) == 0 ? n : -1;
}

PseudoTerminal::WriteResult PseudoTerminal::write(std::span<const uint8_t> bytes, bool wait_delivery, int timeout_ms) {
  WriteResult r;
  const int before = wait_delivery ? pending() : 0;
  while (r.written < bytes.size()) {
    const ssize_t n = ::write(master_, bytes.data() + r.written, bytes.size() - r.written);
    if (n > 0) {
      r.written += static_cast<size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) r.error = errnoText("write " + slave_path_);
      break;
    }
  }
  if (!wait_delivery || r.written == 0 || before < 0) return r;
  // Wait (in wall-clock time: this only bounds how long the kernel may take, it changes no
  // result) until the slave's input queue holds what we wrote.
  // The slave's line discipline holds 4095 bytes: a backlog beyond that never becomes readable.
  const int target = std::min(before + static_cast<int>(r.written), 4095);
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const int now_pending = pending();
    const auto now = std::chrono::steady_clock::now();
    r.wait_us = std::chrono::duration<double, std::micro>(now - start).count();
    if (now_pending < 0 || now_pending >= target) return r;
    if (now >= deadline) {
      r.delivered = false;
      return r;
    }
    if (now_pending == 0) {
      pollfd p{slave_, POLLIN, 0};
      ::poll(&p, 1, 1);  // flushes the pending work (n_tty_poll), else wakes when the bytes land
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(20));  // POLLIN is already set
    }
  }
}

}  // namespace omnindt::echometer
