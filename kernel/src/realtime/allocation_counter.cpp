// Replacement global allocation functions that count while an AllocationGuard is alive.
// Everything forwards to glibc's own allocator (__libc_malloc and friends), so memory
// obtained through any entry point can be released through any other, exactly as with
// the functions replaced here.
#include <tasc/realtime/allocation_counter.hpp>

#include <new>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* ptr);
}

namespace tasc::realtime {
namespace {

// Constant-initialised and trivially destructible: safe to touch from inside malloc at any
// point of a thread's life (no TLS constructor, no guard variable, no allocation).
struct ThreadState {
  int depth;
  AllocationCounts counts;
};
thread_local ThreadState t_state{0, {}};

inline void note_allocation(std::size_t size) noexcept {
  if (t_state.depth > 0) {
    ++t_state.counts.allocations;
    t_state.counts.bytes += size;
  }
}
inline void note_deallocation(const void* ptr) noexcept {
  if (ptr != nullptr && t_state.depth > 0) ++t_state.counts.deallocations;
}

void* new_impl(std::size_t size) {
  note_allocation(size);
  if (size == 0) size = 1;
  for (;;) {
    if (void* p = __libc_malloc(size)) return p;
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void* aligned_new_impl(std::size_t size, std::align_val_t alignment) {
  note_allocation(size);
  if (size == 0) size = 1;
  for (;;) {
    if (void* p = __libc_memalign(static_cast<std::size_t>(alignment), size)) return p;
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void delete_impl(void* ptr) noexcept {
  note_deallocation(ptr);
  __libc_free(ptr);
}

}  // namespace

AllocationGuard::AllocationGuard() noexcept : start_(t_state.counts) {
  ++t_state.depth;
}
AllocationGuard::~AllocationGuard() {
  --t_state.depth;
}

AllocationCounts AllocationGuard::counts() const noexcept {
  AllocationCounts c;
  c.allocations = t_state.counts.allocations - start_.allocations;
  c.deallocations = t_state.counts.deallocations - start_.deallocations;
  c.bytes = t_state.counts.bytes - start_.bytes;
  return c;
}

AllocationPause::AllocationPause() noexcept : saved_depth_(t_state.depth) {
  t_state.depth = 0;
}
AllocationPause::~AllocationPause() {
  t_state.depth = saved_depth_;
}

bool counting_allocations() noexcept {
  return t_state.depth > 0;
}

}  // namespace tasc::realtime

using tasc::realtime::aligned_new_impl;
using tasc::realtime::delete_impl;
using tasc::realtime::new_impl;

// ----- operator new / delete, every replaceable signature -------------------------------

void* operator new(std::size_t size) {
  return new_impl(size);
}
void* operator new[](std::size_t size) {
  return new_impl(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return new_impl(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return new_impl(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return aligned_new_impl(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return aligned_new_impl(size, alignment);
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  try {
    return aligned_new_impl(size, alignment);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  try {
    return aligned_new_impl(size, alignment);
  } catch (...) {
    return nullptr;
  }
}

void operator delete(void* ptr) noexcept {
  delete_impl(ptr);
}
void operator delete[](void* ptr) noexcept {
  delete_impl(ptr);
}
void operator delete(void* ptr, const std::nothrow_t&) noexcept {
  delete_impl(ptr);
}
void operator delete[](void* ptr, const std::nothrow_t&) noexcept {
  delete_impl(ptr);
}
void operator delete(void* ptr, std::size_t) noexcept {
  delete_impl(ptr);
}
void operator delete[](void* ptr, std::size_t) noexcept {
  delete_impl(ptr);
}
void operator delete(void* ptr, std::align_val_t) noexcept {
  delete_impl(ptr);
}
void operator delete[](void* ptr, std::align_val_t) noexcept {
  delete_impl(ptr);
}
void operator delete(void* ptr, std::align_val_t, const std::nothrow_t&) noexcept {
  delete_impl(ptr);
}
void operator delete[](void* ptr, std::align_val_t, const std::nothrow_t&) noexcept {
  delete_impl(ptr);
}
void operator delete(void* ptr, std::size_t, std::align_val_t) noexcept {
  delete_impl(ptr);
}
void operator delete[](void* ptr, std::size_t, std::align_val_t) noexcept {
  delete_impl(ptr);
}

// ----- the C allocator -------------------------------------------------------------------
// Defined in the executable, these interpose glibc's (which supports replacing malloc this
// way); libc's and libstdc++'s own internal calls come here too.

extern "C" {

void* malloc(std::size_t size) noexcept {
  tasc::realtime::note_allocation(size);
  return __libc_malloc(size);
}

void* calloc(std::size_t count, std::size_t size) noexcept {
  tasc::realtime::note_allocation(count * size);
  return __libc_calloc(count, size);
}

void* realloc(void* ptr, std::size_t size) noexcept {
  tasc::realtime::note_allocation(size);
  return __libc_realloc(ptr, size);
}

void free(void* ptr) noexcept {
  tasc::realtime::note_deallocation(ptr);
  __libc_free(ptr);
}

void* memalign(std::size_t alignment, std::size_t size) noexcept {
  tasc::realtime::note_allocation(size);
  return __libc_memalign(alignment, size);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  tasc::realtime::note_allocation(size);
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  tasc::realtime::note_allocation(size);
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}

}  // extern "C"
