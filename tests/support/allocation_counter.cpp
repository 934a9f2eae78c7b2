#include "octane/testing/allocation_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>

// Two ways to see every allocation of the process:
// - normal builds interpose malloc and its siblings and forward to glibc's own entry points;
// - under AddressSanitizer that interposition would bypass the sanitizer's allocator (memory from
//   __libc_malloc later freed by ASan's free crashes), so the counter registers with the
//   sanitizer's allocator hooks instead, which it calls for every allocation (malloc, calloc,
//   realloc, aligned variants and operator new alike).
#if defined(__SANITIZE_ADDRESS__)
#define OCTANE_COUNT_WITH_SANITIZER_HOOKS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define OCTANE_COUNT_WITH_SANITIZER_HOOKS 1
#endif
#endif

namespace {
std::atomic<long> g_allocations{0};
std::atomic<int> g_active{0};
inline void count() {
  if (g_active.load(std::memory_order_relaxed) > 0) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

#if defined(OCTANE_COUNT_WITH_SANITIZER_HOOKS)

// GCC 12 ships the sanitizer runtime's hook entry point without its header
// (<sanitizer/allocator_interface.h> comes with clang); the declaration is the runtime's.
#if __has_include(<sanitizer/allocator_interface.h>)
#include <sanitizer/allocator_interface.h>
#else
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
#endif

namespace {
void onMalloc(const volatile void*, std::size_t) { count(); }
void onFree(const volatile void*) {}
// Installed before main(); the runtime keeps the hooks for the life of the process.
const bool g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(onMalloc, onFree) != 0;
}  // namespace

#else

// glibc's own allocator entry points; the wrappers below count and forward to them.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);
}

namespace {
constexpr bool g_hooks_installed = true;
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}

#endif

namespace octane::testing {

AllocationCounter::AllocationCounter() : start_(g_allocations.load()) { g_active.fetch_add(1); }
AllocationCounter::~AllocationCounter() { g_active.fetch_sub(1); }
long AllocationCounter::allocations() const { return g_allocations.load() - start_; }
void AllocationCounter::reset() { start_ = g_allocations.load(); }

bool allocationCountingWorks() {
  if (!g_hooks_installed) return false;
  AllocationCounter c;
  void* volatile p = std::malloc(16);
  std::free(p);
  return c.allocations() == 1;
}

}  // namespace octane::testing
