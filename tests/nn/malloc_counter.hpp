#pragma once
// Counts C-level heap allocations (malloc, calloc, realloc) of the current thread while a scope
// is armed. Eigen's dynamic matrices allocate through std::malloc, which the operator-new counter
// of anpc_test/allocation_counter.hpp does not see, so the network tests use both. Include this
// header in exactly one .cpp of a test executable.
//
// Without AddressSanitizer it interposes malloc, calloc and realloc and forwards them to glibc's
// own allocator (free stays glibc's: the same allocator). Under AddressSanitizer the allocator
// belongs to the sanitizer, which reports every allocation to an installed hook instead.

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

inline thread_local bool g_malloc_counting = false;
inline thread_local long g_mallocs = 0;

/// RAII: counts the malloc calls between construction and `count()`.
class MallocCounter {
 public:
  MallocCounter() {
    g_mallocs = 0;
    g_malloc_counting = true;
  }
  ~MallocCounter() { g_malloc_counting = false; }
  MallocCounter(const MallocCounter&) = delete;
  MallocCounter& operator=(const MallocCounter&) = delete;
  [[nodiscard]] long count() const { return g_mallocs; }
};

}  // namespace anpc_test

#if defined(ANPC_TEST_ASAN)
namespace anpc_test_malloc_hook {
inline void on_malloc(const volatile void*, std::size_t) {
  if (anpc_test::g_malloc_counting) ++anpc_test::g_mallocs;
}
inline void on_free(const volatile void*) {}
inline const int installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace anpc_test_malloc_hook
#else
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t count, std::size_t size);
extern "C" void* __libc_realloc(void* pointer, std::size_t size);
extern "C" void* malloc(std::size_t size) noexcept {
  if (anpc_test::g_malloc_counting) ++anpc_test::g_mallocs;
  return __libc_malloc(size);
}
// The compiler merges malloc + memset into calloc, so calloc is counted as well.
extern "C" void* calloc(std::size_t count, std::size_t size) noexcept {
  if (anpc_test::g_malloc_counting) ++anpc_test::g_mallocs;
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, std::size_t size) noexcept {
  if (anpc_test::g_malloc_counting) ++anpc_test::g_mallocs;
  return __libc_realloc(pointer, size);
}
#endif
