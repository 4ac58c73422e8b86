// Counts heap allocations of the calling thread while an AllocationCounter is alive, by interposing
// the malloc family (Eigen allocates through malloc) and the global operator new (which glibc's
// libstdc++ routes to malloc, so it is counted there too).
// Under AddressSanitizer the malloc family belongs to the sanitizer (replacing it aborts the
// program at start), so the count comes from the sanitizer's own allocation hook instead: it sees
// every malloc and operator new, so the tests assert the same thing in both builds.
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "planning_test_util.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define DDPNAV_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DDPNAV_ASAN 1
#endif
#endif

#ifdef DDPNAV_ASAN
#include <sanitizer/allocator_interface.h>

namespace {
thread_local bool counting = false;
thread_local std::int64_t allocations = 0;
void on_malloc(const volatile void*, std::size_t) {
  if (counting) ++allocations;
}
void on_free(const volatile void*) {}
const int hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace

#else

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace {
thread_local bool counting = false;
thread_local std::int64_t allocations = 0;
inline void note() {
  if (counting) ++allocations;
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  note();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  note();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  note();
  *out = __libc_memalign(a, n);
  return *out == nullptr ? 12 /* ENOMEM */ : 0;
}
}
#endif  // DDPNAV_ASAN

namespace ddpnav::test {
AllocationCounter::AllocationCounter() {
#ifdef DDPNAV_ASAN
  (void)hooks_installed;
#endif
  allocations = 0;
  counting = true;
}
AllocationCounter::~AllocationCounter() { counting = false; }
std::int64_t AllocationCounter::count() const { return allocations; }
}  // namespace ddpnav::test
