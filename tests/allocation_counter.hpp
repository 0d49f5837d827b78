#pragma once
// Counts every global operator new of the test binary that includes this header (include
// it from exactly one source file of a binary of its own: it replaces the global
// allocation functions). allocations() before and after a call tells whether it allocated.

#include <atomic>
#include <cstdlib>
#include <new>

namespace jawsim::testing {
inline std::atomic<long> g_allocations{0};
inline long allocations() {
  return g_allocations.load();
}
}  // namespace jawsim::testing

void* operator new(std::size_t n) {
  ++jawsim::testing::g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
