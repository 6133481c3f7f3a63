#pragma once
// Counts every heap allocation the current thread makes while an AllocationCounter is alive:
// operator new (libstdc++'s calls malloc, or aligned_alloc for over-aligned types), Eigen's
// dynamic matrices (Eigen::internal::aligned_malloc calls std::malloc) and any C allocation.
// Include this header in exactly one .cpp of a test executable;
// tests/support/allocation_counter_test.cpp checks that it sees each kind.
//
// The count is taken where all of them meet, the C allocator:
// - Without AddressSanitizer the header interposes malloc, calloc, realloc, aligned_alloc,
//   posix_memalign and memalign, counts, and forwards to glibc's own allocator (free stays
//   glibc's: the same allocator).
// - Under AddressSanitizer the allocator belongs to the sanitizer and cannot be replaced; the
//   sanitizer reports every allocation it makes (malloc and operator new alike) to the hook
//   installed here.

#include <cerrno>
#include <cstddef>
#include <cstdlib>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ANPC_TEST_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define ANPC_TEST_ASAN 1
#endif

#if defined(ANPC_TEST_ASAN)
// Declared here: GCC installs the sanitizer runtime but not its interface headers.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
#endif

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
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  [[nodiscard]] long count() const { return g_allocations; }
};

inline void count_allocation() {
  if (g_counting) ++g_allocations;
}

}  // namespace anpc_test

#if defined(ANPC_TEST_ASAN)
namespace anpc_test_malloc_hook {
inline void on_malloc(const volatile void*, std::size_t) { anpc_test::count_allocation(); }
inline void on_free(const volatile void*) {}
inline const int installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace anpc_test_malloc_hook
#else
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t count, std::size_t size);
extern "C" void* __libc_realloc(void* pointer, std::size_t size);
extern "C" void* __libc_memalign(std::size_t alignment, std::size_t size);
extern "C" void* malloc(std::size_t size) noexcept {
  anpc_test::count_allocation();
  return __libc_malloc(size);
}
// The compiler merges malloc + memset into calloc, so calloc is counted as well.
extern "C" void* calloc(std::size_t count, std::size_t size) noexcept {
  anpc_test::count_allocation();
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, std::size_t size) noexcept {
  anpc_test::count_allocation();
  return __libc_realloc(pointer, size);
}
extern "C" void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  anpc_test::count_allocation();
  return __libc_memalign(alignment, size);
}
extern "C" void* memalign(std::size_t alignment, std::size_t size) noexcept {
  anpc_test::count_allocation();
  return __libc_memalign(alignment, size);
}
extern "C" int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  anpc_test::count_allocation();
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
#endif
