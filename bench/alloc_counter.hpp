// Heap allocations of the calling thread, counted by replacement malloc / calloc / realloc /
// aligned allocation functions (alloc_counter.cpp): unlike heap_counter.cpp (operator new
// only), this also sees Eigen's dynamic-size storage, which comes from std::malloc.
// libstdc++'s operator new calls malloc, so it is counted too. For tasc-bench-kernel.
#pragma once

#include <cstdint>

namespace tasc::bench {

/// Counts the calling thread's heap allocations while alive.
class AllocationScope {
 public:
  AllocationScope() noexcept;
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  std::uint64_t allocations() const noexcept;

 private:
  std::uint64_t start_;
};

}  // namespace tasc::bench
