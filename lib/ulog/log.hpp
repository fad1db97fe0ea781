#pragma once
// Text for the flight log from anywhere: OMNI_INFO("tilt %d saturated", i) publishes a
// log_message (which the logger writes as a ULog 'L' message) and echoes it on stderr.
// Safe from any thread. Never blocks (a bus publish). log_message holds 126 characters, as in
// PX4: a longer line is published as up to four consecutive messages, the continuations starting
// with kLogContinuation; past kMaxLogLine characters it is cut.

#include <cstddef>
#include <cstdint>

namespace ulog {

inline constexpr size_t kMaxLogLine = 480;  // four messages (log_message's queue holds eight)
inline constexpr char kLogContinuation[] = "... ";

enum class Severity : uint8_t { Emerg = 0, Alert = 1, Crit = 2, Err = 3, Warning = 4, Notice = 5, Info = 6, Debug = 7 };

void log_printf(Severity severity, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
// Whether log_printf also prints to stderr (default true; tests turn it off).
void log_set_echo(bool echo);

}  // namespace ulog

#define OMNI_DEBUG(...) ::ulog::log_printf(::ulog::Severity::Debug, __VA_ARGS__)
#define OMNI_INFO(...) ::ulog::log_printf(::ulog::Severity::Info, __VA_ARGS__)
#define OMNI_WARN(...) ::ulog::log_printf(::ulog::Severity::Warning, __VA_ARGS__)
#define OMNI_ERR(...) ::ulog::log_printf(::ulog::Severity::Err, __VA_ARGS__)
