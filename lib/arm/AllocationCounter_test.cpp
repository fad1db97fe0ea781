// Counts every global operator new in the test binary, so tests can prove that per-cycle code
// does not touch the heap.
#include "arm/AllocationCounter_test.hpp"

#include <cstdlib>
#include <new>

namespace omnindt::arm::test {
std::atomic<std::size_t> g_allocations{0};
}  // namespace omnindt::arm::test

namespace {
void *countedAlloc(std::size_t size) {
  omnindt::arm::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void *p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}
}  // namespace

void *operator new(std::size_t size) { return countedAlloc(size); }
void *operator new[](std::size_t size) { return countedAlloc(size); }
void operator delete(void *p) noexcept { std::free(p); }
void operator delete[](void *p) noexcept { std::free(p); }
void operator delete(void *p, std::size_t) noexcept { std::free(p); }
void operator delete[](void *p, std::size_t) noexcept { std::free(p); }
