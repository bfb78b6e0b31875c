// tests/common/alloc_counter.hpp — counts heap allocations made by a piece of code on this
// thread, by replacing the global operator new/delete of the test executable.
//
//   #include "tests/common/alloc_counter.hpp"   // in ONE source file of the executable
//   const long n = test_alloc::allocations_in([&] { synth.run(p, pose, &out); });
//   EXPECT_EQ(n, 0);
//
// Pitfall: the replacements are definitions (they cannot be inline): include this header in a
// single translation unit per test executable, or the link fails with duplicate symbols.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace test_alloc {
inline std::atomic<long> count{0};
inline thread_local bool counting = false;

// Allocations (operator new calls) made on this thread while f runs.
template <typename F>
long allocations_in(F&& f) {
  count = 0;
  counting = true;
  f();
  counting = false;
  return count.load();
}
}  // namespace test_alloc

void* operator new(std::size_t n) {
  if (test_alloc::counting) test_alloc::count.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
