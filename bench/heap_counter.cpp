// Replaces the global operator new/delete of the benchmark binary with versions that count
// allocations, so tasc-bench-task can show that its measured bodies never touch the heap.
// (A separate translation unit: GCC flags malloc/free inside inlined replacements as a
// new/delete mismatch, -Wmismatched-new-delete.)
#include "heap_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

namespace tasc::bench {
std::uint64_t heap_allocations() {
  return g_allocations.load(std::memory_order_relaxed);
}
}  // namespace tasc::bench

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return ::operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
