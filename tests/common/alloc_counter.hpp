// tests/common/alloc_counter.hpp — counts heap allocations made by a piece of code on this
// thread, by replacing the global operator new/delete of the test executable.
//
//   #include "tests/common/alloc_counter.hpp"   // in ONE source file of the executable
//   const long n = test_alloc::allocations_in([&] { synth.run(p, pose, &out); });
//   EXPECT_EQ(n, 0);
//
// Every replaceable form is replaced — plain, array, nothrow, aligned (C++17), sized — and each
// new/delete pair uses the same allocator (malloc / aligned_alloc, both freed by free). Replacing
// only the plain form would leave the library's (or a sanitizer's) array and aligned forms in
// place, pairing our malloc with their delete: ASan reports alloc-dealloc mismatches then.
// Pitfall: the replacements are definitions (they cannot be inline): include this header in a
// single translation unit per test executable, or the link fails with duplicate symbols.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace test_alloc {
inline std::atomic<long> count{0};
inline thread_local bool counting = false;

// Allocations (operator new calls of any form) made on this thread while f runs.
template <typename F>
long allocations_in(F&& f) {
  count = 0;
  counting = true;
  f();
  counting = false;
  return count.load();
}

inline void* allocate(std::size_t n, std::size_t align) noexcept {
  if (counting) count.fetch_add(1, std::memory_order_relaxed);
  if (n == 0) n = 1;
  if (align <= alignof(std::max_align_t)) return std::malloc(n);
  // aligned_alloc wants a size that is a multiple of the alignment (a power of two).
  return std::aligned_alloc(align, (n + align - 1) & ~(align - 1));
}
inline void* allocate_or_throw(std::size_t n, std::size_t align) {
  if (void* p = allocate(n, align)) return p;
  throw std::bad_alloc();
}
}  // namespace test_alloc

// Plain and array.
void* operator new(std::size_t n) { return test_alloc::allocate_or_throw(n, 0); }
void* operator new[](std::size_t n) { return test_alloc::allocate_or_throw(n, 0); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
// Nothrow.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return test_alloc::allocate(n, 0);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return test_alloc::allocate(n, 0);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
// Aligned (over-aligned types, alignas > 16).
void* operator new(std::size_t n, std::align_val_t a) {
  return test_alloc::allocate_or_throw(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return test_alloc::allocate_or_throw(n, std::size_t(a));
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return test_alloc::allocate(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return test_alloc::allocate(n, std::size_t(a));
}
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
