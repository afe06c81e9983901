// The heap-allocation counter: the proof that a real-time path does not allocate, for the
// tests and the benchmarks (library tasc::allocation_counter, kernel/src/realtime).
//
// Linking tasc::allocation_counter into an executable replaces the global operator new /
// new[] / delete / delete[] (every variant: plain, nothrow, sized, aligned) and the C
// allocator entry points malloc / calloc / realloc / free (plus aligned_alloc,
// posix_memalign, memalign), forwarding to glibc's __libc_* functions. Calls are counted
// only on a thread that currently has an AllocationGuard alive, so gtest's own
// bookkeeping outside the guarded scope and other threads never show up.
//
//   {
//     tasc::realtime::AllocationGuard guard;
//     code_that_must_not_allocate();
//     const auto n = guard.counts();     // read before leaving the scope
//   }
//   EXPECT_EQ(n.allocations, 0);
//
// Assert outside the guard (or inside an AllocationPause): a failing gtest assertion
// allocates its message.
#pragma once

#include <cstddef>

namespace tasc::realtime {

struct AllocationCounts {
  long allocations = 0;    // operator new*, malloc, calloc, realloc, aligned allocations
  long deallocations = 0;  // operator delete* and free of a non-null pointer
  std::size_t bytes = 0;   // requested bytes of the allocations
};

/// Counts the heap traffic of the current thread while it is alive. Guards nest; each
/// one reports what happened since it was constructed.
class AllocationGuard {
 public:
  AllocationGuard() noexcept;
  ~AllocationGuard();
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;

  /// Allocations, deallocations and bytes on this thread since construction.
  AllocationCounts counts() const noexcept;
  long allocations() const noexcept { return counts().allocations; }
  long deallocations() const noexcept { return counts().deallocations; }

 private:
  AllocationCounts start_;
};

/// Suspends counting on this thread for its lifetime (e.g. around a diagnostic that
/// allocates inside a guarded region).
class AllocationPause {
 public:
  AllocationPause() noexcept;
  ~AllocationPause();
  AllocationPause(const AllocationPause&) = delete;
  AllocationPause& operator=(const AllocationPause&) = delete;

 private:
  int saved_depth_;
};

/// True while an AllocationGuard (and no AllocationPause) is active on this thread.
bool counting_allocations() noexcept;

/// Keeps the optimiser from proving a value or allocation unused (and deleting it).
template <class T>
inline void do_not_optimize(const T& value) {
  asm volatile("" : : "r,m"(value) : "memory");
}
inline void clobber_memory() {
  asm volatile("" : : : "memory");
}

}  // namespace tasc::realtime
