#include "ulog/log.hpp"

#include <atomic>
#include <cstdarg>
#include <cstdio>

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
  log_message_s msg{};
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(msg.text, sizeof(msg.text), fmt, args);
  va_end(args);
  msg.severity = static_cast<uint8_t>(severity);
  msg.timestamp = hrt_absolute_time();
  pub.publish(msg);
  if (g_echo.load(std::memory_order_relaxed)) {
    std::fprintf(stderr, "%-6s %s\n", kNames[static_cast<int>(severity) & 7], msg.text);
  }
}

}  // namespace ulog
