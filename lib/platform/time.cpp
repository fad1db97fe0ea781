#include "platform/time.hpp"

#include <atomic>
#include <ctime>

namespace {

hrt_abstime monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<hrt_abstime>(ts.tv_sec) * 1000000ULL + static_cast<hrt_abstime>(ts.tv_nsec) / 1000ULL;
}

const hrt_abstime g_boot_us = monotonic_us();
std::atomic<bool> g_lockstep{false};
std::atomic<hrt_abstime> g_lockstep_time{0};

}  // namespace

hrt_abstime hrt_absolute_time() {
  if (g_lockstep.load(std::memory_order_relaxed)) {
    return g_lockstep_time.load(std::memory_order_acquire);
  }
  return monotonic_us() - g_boot_us;
}

hrt_abstime hrt_elapsed_time(const hrt_abstime *then) {
  const hrt_abstime now = hrt_absolute_time();
  return now > *then ? now - *then : 0;
}

namespace platform {

void clock_use_realtime() { g_lockstep.store(false); }

void clock_use_lockstep(hrt_abstime start_us) {
  g_lockstep_time.store(start_us);
  g_lockstep.store(true);
}

ClockSource clock_source() { return g_lockstep.load() ? ClockSource::Lockstep : ClockSource::RealTime; }

bool clock_set_lockstep_time(hrt_abstime t) {
  hrt_abstime current = g_lockstep_time.load(std::memory_order_relaxed);
  if (t < current) {
    return false;
  }
  g_lockstep_time.store(t, std::memory_order_release);
  return true;
}

hrt_abstime wall_time_us() { return monotonic_us() - g_boot_us; }

}  // namespace platform
