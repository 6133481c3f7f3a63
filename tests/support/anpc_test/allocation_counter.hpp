#pragma once
// Counts heap allocations made by the current thread while a scope is armed. Include this header
// in exactly one .cpp of a test executable: it replaces the global operator new.

#include <atomic>
#include <cstdlib>
#include <new>

namespace anpc_test {

inline thread_local bool g_counting = false;
inline thread_local long g_allocations = 0;

/// RAII: counts the allocations between construction and `count()`.
class AllocationCounter {
 public:
  AllocationCounter() {
    g_allocations = 0;
    g_counting = true;
  }
  ~AllocationCounter() { g_counting = false; }
  [[nodiscard]] long count() const { return g_allocations; }
};

}  // namespace anpc_test

inline void* anpc_test_counted_alloc(std::size_t n) {
  if (anpc_test::g_counting) ++anpc_test::g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}

void* operator new(std::size_t n) { return anpc_test_counted_alloc(n); }
void* operator new[](std::size_t n) { return anpc_test_counted_alloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
