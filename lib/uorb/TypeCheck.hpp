#pragma once
// The check that a typed accessor's struct is the topic's message: sizeof(T) must equal the
// generated metadata's o_size, or the bus would copy o_size bytes into (or out of) a struct of
// another size. The topic is a run-time pointer (ORB_ID), so the check is a run-time compare
// (one load, one compare); a mismatch is refused (the accessor returns false) and reported
// once per accessor object. Raw buffers go through the untyped update(void *) / copy(void *).
//
// lib/uorb cannot use the log macros (lib/ulog depends on the bus): reports go to a reporter
// that lib/ulog installs (the flight log); until then, to stderr.

#include <atomic>
#include <cstddef>
#include <type_traits>

#include "uorb/orb_metadata.hpp"

namespace uORB {

using MisuseReporter = void (*)(const char *text);
// Where bus misuse is reported; nullptr restores the default (stderr).
void set_misuse_reporter(MisuseReporter reporter);
void report_misuse(const char *text);

// Reports "<accessor>: <struct size> byte struct for topic <name> of <o_size> bytes: refused".
void report_size_mismatch(const orb_metadata *meta, size_t type_size, const char *accessor);

// Compile-time part: what can be a message at all.
template <typename T>
constexpr void static_check_message_type() {
  static_assert(!std::is_arithmetic_v<T> && !std::is_pointer_v<T>,
                "typed uORB accessors take a generated message struct; pass raw buffers as void *");
  static_assert(std::is_trivially_copyable_v<T> && sizeof(T) % 8 == 0, "uORB messages are generated structs");
}

// Run-time part: the struct is this topic's. `reported` makes the report once per accessor.
template <typename T>
bool message_type_matches(const orb_metadata *meta, std::atomic<bool> &reported, const char *accessor) {
  static_check_message_type<T>();
  if (meta != nullptr && meta->o_size == sizeof(T)) [[likely]] {
    return true;
  }
  if (!reported.exchange(true, std::memory_order_relaxed)) {
    report_size_mismatch(meta, sizeof(T), accessor);
  }
  return false;
}

}  // namespace uORB
