#include "firmware/core/alloc_guard.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void __real_free(void*);
}

namespace {
// Relaxed atomics: the firmware is single-threaded, but tests may run helpers in threads.
std::atomic<std::uint64_t> g_total{0};
std::atomic<std::uint64_t> g_after_arm{0};
std::atomic<bool> g_armed{false};

inline void note_alloc() {
  g_total.fetch_add(1, std::memory_order_relaxed);
  if (g_armed.load(std::memory_order_relaxed)) g_after_arm.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace exo::alloc_guard {
void arm() { g_armed.store(true, std::memory_order_relaxed); }
void disarm() { g_armed.store(false, std::memory_order_relaxed); }
bool armed() { return g_armed.load(std::memory_order_relaxed); }
std::uint64_t total_count() { return g_total.load(std::memory_order_relaxed); }
std::uint64_t after_arm_count() { return g_after_arm.load(std::memory_order_relaxed); }
void reset_after_arm_count() { g_after_arm.store(0, std::memory_order_relaxed); }
}  // namespace exo::alloc_guard

extern "C" {
void* __wrap_malloc(std::size_t n) {
  note_alloc();
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t m) {
  note_alloc();
  return __real_calloc(n, m);
}
void* __wrap_realloc(void* p, std::size_t n) {
  note_alloc();
  return __real_realloc(p, n);
}
void __wrap_free(void* p) { __real_free(p); }
}

// Replaceable global allocation functions. Failure handling follows the standard only where
// the image can reach it: without exceptions, a failed allocation aborts.
void* operator new(std::size_t n) {
  void* p = __wrap_malloc(n ? n : 1);
  if (!p) std::abort();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return __wrap_malloc(n ? n : 1); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return __wrap_malloc(n ? n : 1); }
void operator delete(void* p) noexcept { __wrap_free(p); }
void operator delete[](void* p) noexcept { __wrap_free(p); }
void operator delete(void* p, std::size_t) noexcept { __wrap_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __wrap_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { __wrap_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { __wrap_free(p); }
