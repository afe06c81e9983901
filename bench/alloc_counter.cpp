// Replacement C allocation functions that count the calling thread's allocations while an
// AllocationScope is alive; everything forwards to glibc's own allocator (__libc_*), so
// memory from any entry point can be released through any other. Defined in the
// executable, these interpose glibc's (which supports replacing malloc this way).
#include "alloc_counter.hpp"

#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* ptr);
}

namespace {
// Constant-initialised and trivially destructible: safe from inside malloc at any time.
thread_local int t_depth = 0;
thread_local std::uint64_t t_allocations = 0;
inline void note() noexcept {
  if (t_depth > 0) ++t_allocations;
}
}  // namespace

namespace tasc::bench {
AllocationScope::AllocationScope() noexcept : start_(t_allocations) {
  ++t_depth;
}
AllocationScope::~AllocationScope() {
  --t_depth;
}
std::uint64_t AllocationScope::allocations() const noexcept {
  return t_allocations - start_;
}
}  // namespace tasc::bench

extern "C" {

void* malloc(std::size_t size) noexcept {
  note();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  note();
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, std::size_t size) noexcept {
  note();
  return __libc_realloc(ptr, size);
}
void free(void* ptr) noexcept {
  __libc_free(ptr);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  note();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  note();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  note();
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}

}  // extern "C"
