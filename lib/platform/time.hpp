#pragma once
// The platform clock: microseconds since boot, from one of two sources chosen at boot.
//  - RealTime: CLOCK_MONOTONIC, offset so that boot is 0.
//  - Lockstep: virtual time, advanced only by the lockstep executor (the simulator or a test).
// All flight code reads time through hrt_absolute_time(); nothing reads the OS clock directly,
// which is what makes a lockstep run reproducible byte for byte.

#include <cstdint>

using hrt_abstime = uint64_t;

namespace time_literals {
constexpr hrt_abstime operator""_s(unsigned long long seconds) { return seconds * 1000000ULL; }
constexpr hrt_abstime operator""_s(long double seconds) { return static_cast<hrt_abstime>(seconds * 1e6L); }
constexpr hrt_abstime operator""_ms(unsigned long long ms) { return ms * 1000ULL; }
constexpr hrt_abstime operator""_ms(long double ms) { return static_cast<hrt_abstime>(ms * 1e3L); }
constexpr hrt_abstime operator""_us(unsigned long long us) { return us; }
}  // namespace time_literals

// Current platform time (us since boot).
hrt_abstime hrt_absolute_time();

// Time elapsed since *then (us); 0 if *then is in the future.
hrt_abstime hrt_elapsed_time(const hrt_abstime *then);

namespace platform {

enum class ClockSource { RealTime, Lockstep };

// Selects the clock source. Lockstep time starts at start_us; switching is meant for boot and
// tests, not for a running image.
void clock_use_realtime();
void clock_use_lockstep(hrt_abstime start_us = 0);
ClockSource clock_source();

// Lockstep only: moves virtual time forward to t. Going backwards is refused (returns false):
// the clock is monotonic by contract.
bool clock_set_lockstep_time(hrt_abstime t);

// Wall-clock microseconds (CLOCK_MONOTONIC), whatever the source: for perf counters and
// benchmarks, never for control.
hrt_abstime wall_time_us();

}  // namespace platform
