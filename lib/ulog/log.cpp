#include "ulog/log.hpp"

#include <atomic>
#include <cstdarg>
#include <algorithm>
#include <cstdio>
#include <cstring>

#include "platform/time.hpp"
#include "uorb/Publication.hpp"
#include "uorb/TypeCheck.hpp"
#include "uorb/topics/log_message.hpp"

namespace ulog {

namespace {
std::atomic<bool> g_echo{true};
constexpr const char *kNames[] = {"EMERG", "ALERT", "CRIT", "ERROR", "WARN", "NOTICE", "INFO", "DEBUG"};
}  // namespace

void log_set_echo(bool echo) { g_echo = echo; }

namespace {
// Bus misuse (a typed accessor with the wrong struct) reaches the flight log like any error.
void report_bus_misuse(const char *text) { log_printf(Severity::Err, "%s", text); }
[[maybe_unused]] const bool g_bus_reporter_installed = (uORB::set_misuse_reporter(&report_bus_misuse), true);
}  // namespace

void log_printf(Severity severity, const char *fmt, ...) {
  // One publication for the process; concurrent publishers are serialised by the bus.
  static uORB::Publication<log_message_s> pub{ORB_ID(log_message)};
  char text[kMaxLogLine + 1];
  va_list args;
  va_start(args, fmt);
  const int formatted = std::vsnprintf(text, sizeof(text), fmt, args);
  va_end(args);
  const size_t length = formatted < 0 ? 0 : std::min(static_cast<size_t>(formatted), kMaxLogLine);
  // log_message carries 126 characters (PX4's size). A longer line (a path, a cycle's result) goes
  // out as consecutive messages, each continuation starting with kLogContinuation, so the flight
  // log keeps all of it instead of a line cut mid-word.
  const hrt_abstime now = hrt_absolute_time();
  constexpr size_t kRoom = sizeof(log_message_s::text) - 1;
  constexpr size_t kMarker = sizeof(kLogContinuation) - 1;
  size_t offset = 0;
  do {
    log_message_s msg{};
    msg.severity = static_cast<uint8_t>(severity);
    msg.timestamp = now;
    size_t used = 0;
    if (offset > 0) {
      std::memcpy(msg.text, kLogContinuation, kMarker);
      used = kMarker;
    }
    const size_t take = std::min(length - offset, kRoom - used);
    std::memcpy(msg.text + used, text + offset, take);
    offset += take;
    pub.publish(msg);
  } while (offset < length);
  if (g_echo.load(std::memory_order_relaxed)) {
    std::fprintf(stderr, "%-6s %s%s\n", kNames[static_cast<int>(severity) & 7], text,
                 formatted > static_cast<int>(kMaxLogLine) ? "..." : "");
  }
}

}  // namespace ulog
