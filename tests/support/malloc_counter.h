#pragma once
// Heap-allocation counter for "no allocation in steady state" checks (tests and benchmarks).
// Interposing malloc catches operator new (libstdc++ calls malloc) and Eigen's aligned_malloc.
// Counts only while g_counting is set. Not under AddressSanitizer or ThreadSanitizer, which own
// malloc themselves (QS_COUNT_MALLOC is then 0). Include it in exactly one source file of an executable.
#include <cstddef>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define QS_COUNT_MALLOC 0
#else
#define QS_COUNT_MALLOC 1
extern "C" void* __libc_malloc(size_t size);
extern "C" void* __libc_realloc(void* ptr, size_t size);
extern "C" void* __libc_calloc(size_t n, size_t size);
namespace {
thread_local long g_allocations = 0;
thread_local bool g_counting = false;
}  // namespace
extern "C" void* malloc(size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(size);
}
extern "C" void* realloc(void* ptr, size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_realloc(ptr, size);
}
extern "C" void* calloc(size_t n, size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_calloc(n, size);
}
#endif
