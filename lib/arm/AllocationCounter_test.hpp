#pragma once
#include <atomic>
#include <cstddef>

namespace omnindt::arm::test {
// Number of global operator new calls so far in this test binary.
extern std::atomic<std::size_t> g_allocations;
inline std::size_t allocations() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace omnindt::arm::test
