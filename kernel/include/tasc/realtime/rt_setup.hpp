// Real-time set-up of a process and of a cycle thread, where the system permits it, and a
// report of what was and was not granted (POSIX / Linux; no hardware).
//
//   process (once, before the threads exist): mlockall(MCL_CURRENT | MCL_FUTURE), heap
//                                              prefault (malloc never returns memory to the
//                                              system afterwards: no mmap, no trim)
//   cycle thread (on itself):                  SCHED_FIFO at a priority, CPU affinity, stack
//                                              prefault
//
// Nothing here throws or aborts when a right is missing (a normal user, a container
// without CAP_SYS_NICE / CAP_IPC_LOCK): each step records whether it was granted and why
// not, and the loop runs anyway. RealtimeGrant::summary() says it in one line.
#pragma once

#include <time.h>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <string>

namespace tasc::realtime {

// ----- the clock ------------------------------------------------------------------------------
/// CLOCK_MONOTONIC in nanoseconds.
inline std::int64_t monotonic_ns() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// Sleeps until the absolute CLOCK_MONOTONIC time `ns` (clock_nanosleep with
/// TIMER_ABSTIME; a signal interrupting it (EINTR) resumes the same absolute sleep, so the
/// wake-up time never shifts). Returns at once if `ns` has passed.
inline void sleep_until_ns(std::int64_t ns) noexcept {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// ----- settings and report ----------------------------------------------------------------------
/// The CPU of the cycle thread: kNoAffinity leaves it to the scheduler, kLastCpu takes the
/// last CPU the process may run on, n >= 0 takes CPU n.
inline constexpr int kNoAffinity = -1;
inline constexpr int kLastCpu = -2;

struct RealtimeSettings {
  bool enabled = true;      // false: ask for nothing (a plain thread), report "not requested"
  int priority = 80;        // SCHED_FIFO priority 1..99 of the cycle thread; 0: SCHED_OTHER
  int cpu = kLastCpu;       // CPU affinity of the cycle thread
  bool lock_memory = true;  // mlockall(MCL_CURRENT | MCL_FUTURE) for the run (undone after)
  std::size_t stack_size = std::size_t{2} << 20;        // the cycle thread's stack, bytes
  std::size_t stack_prefault = std::size_t{512} << 10;  // touched before the first cycle
  std::size_t heap_prefault = std::size_t{4} << 20;     // malloc'd, touched and freed before it
  bool warn = true;  // one line on stderr when something asked for was not granted
};

/// One step of the set-up: asked for, granted, and if not, why (errno text or a reason).
struct GrantItem {
  bool requested = false;
  bool granted = false;
  std::string detail;  // e.g. "SCHED_FIFO 80", "CPU 1", "512 KiB"
  std::string error;   // why not granted
};

struct RealtimeGrant {
  GrantItem scheduler;    // SCHED_FIFO of the cycle thread
  GrantItem affinity;     // CPU affinity of the cycle thread
  GrantItem memory_lock;  // mlockall
  GrantItem stack_prefault;
  GrantItem heap_prefault;
  GrantItem watchdog_scheduler;  // SCHED_FIFO (cycle priority + 1) of the watchdog thread
  bool is_root = false;

  /// All requested items granted.
  bool complete() const;
  /// One line, e.g. "SCHED_FIFO 80: granted; CPU 1: granted; mlockall: NOT granted (...)".
  std::string summary() const;
  /// The items that were requested and not granted, in one line; empty if none.
  std::string denied() const;
};

// ----- the steps (not real-time; call before the first cycle) -----------------------------------
/// mlockall(MCL_CURRENT | MCL_FUTURE) if `s.lock_memory`. Skipped (not granted) when the
/// process has neither CAP_IPC_LOCK nor an unlimited RLIMIT_MEMLOCK: with a finite limit,
/// MCL_FUTURE would make later allocations of the process fail once the limit is reached.
GrantItem lock_memory(const RealtimeSettings& s);
/// munlockall() if lock_memory() granted it.
void unlock_memory(const GrantItem& lock);
/// Stops malloc from returning memory to the system (M_TRIM_THRESHOLD, M_MMAP_MAX) and
/// touches `s.heap_prefault` bytes of heap once, so that later allocations of non-real-time
/// threads do not page-fault the real-time one's memory lock.
GrantItem prefault_heap(const RealtimeSettings& s);

/// On the calling thread: SCHED_FIFO at `priority` (0: leave SCHED_OTHER, not requested).
GrantItem set_fifo_priority(int priority);
/// On the calling thread: pin to `cpu` (kNoAffinity: not requested, kLastCpu: the last CPU
/// of the process's affinity mask).
GrantItem set_cpu_affinity(int cpu);
/// On the calling thread: touches `bytes` of stack below the caller.
GrantItem prefault_stack(std::size_t bytes);

/// CAP_IPC_LOCK / CAP_SYS_NICE in the effective set (or uid 0 without a capability file).
bool has_capability(int cap);

/// Human-readable byte count ("512 KiB", "4 MiB").
std::string bytes_text(std::size_t bytes);

}  // namespace tasc::realtime
