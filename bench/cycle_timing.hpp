// Per-iteration timing outside Google Benchmark (which gives no percentiles): a
// distribution summary, and the real-time scheduling a measurement can ask for
// (SCHED_FIFO, a pinned CPU, locked memory), with what the system granted.
#pragma once

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace tasc::bench {

inline std::int64_t monotonic_ns() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec;
}

struct Distribution {
  std::size_t n = 0;
  double min = -1, median = -1, p99 = -1, p999 = -1, max = -1, mean = -1;  // ns
};

/// Nearest-rank percentiles of `v` (sorted in place).
inline Distribution summarize(std::vector<double>& v) {
  Distribution d;
  d.n = v.size();
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  const auto rank = [&](double p) {
    const std::size_t k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
  };
  d.min = v.front();
  d.median = rank(0.5);
  d.p99 = rank(0.99);
  d.p999 = rank(0.999);
  d.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  d.mean = sum / static_cast<double>(v.size());
  return d;
}

/// What a thread asked for and got: SCHED_FIFO at `priority` (0: not asked), a CPU (-1:
/// not pinned), mlockall.
struct Scheduling {
  bool fifo = false;
  int priority = 0;
  int cpu = -1;
  bool locked = false;
  std::string note;  // why something was not granted
  std::string describe() const {
    std::string s = fifo ? "SCHED_FIFO " + std::to_string(priority) : std::string("SCHED_OTHER");
    s += cpu >= 0 ? ", pinned to CPU " + std::to_string(cpu) : std::string(", not pinned");
    s += locked ? ", mlockall" : "";
    if (!note.empty()) s += " (" + note + ")";
    return s;
  }
};

/// Asks for real-time scheduling for the calling thread; returns what was granted.
inline Scheduling request_realtime(int priority, int cpu, bool lock_memory) {
  Scheduling s;
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    if (pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0)
      s.cpu = cpu;
    else
      s.note += "CPU " + std::to_string(cpu) + " refused; ";
  }
  if (lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
      s.locked = true;
    else
      s.note += std::string("mlockall: ") + std::strerror(errno) + "; ";
  }
  if (priority > 0) {
    sched_param p{};
    p.sched_priority = priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    if (rc == 0) {
      s.fifo = true;
      s.priority = priority;
    } else {
      s.note += std::string("SCHED_FIFO: ") + std::strerror(rc) + "; ";
    }
  }
  if (s.note.size() >= 2) s.note.resize(s.note.size() - 2);
  return s;
}

/// Back to SCHED_OTHER on every CPU, memory unlocked.
inline void release_realtime(const Scheduling& s, int ncpus) {
  sched_param p{};
  p.sched_priority = 0;
  if (s.fifo) pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
  if (s.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int i = 0; i < ncpus; ++i) CPU_SET(i, &set);
    pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  }
  if (s.locked) munlockall();
}

}  // namespace tasc::bench
