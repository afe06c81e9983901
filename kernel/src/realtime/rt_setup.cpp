#include <tasc/realtime/rt_setup.hpp>

#include <alloca.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace tasc::realtime {

namespace {

constexpr int kCapIpcLock = 14;  // linux/capability.h
constexpr std::size_t kPage = 4096;

std::string errno_text(int e) {
  return std::strerror(e);
}

void append(std::string& out, const char* name, const GrantItem& g, bool only_denied) {
  if (!g.requested) {
    if (!only_denied) out += std::string(out.empty() ? "" : "; ") + name + ": not requested";
    return;
  }
  if (only_denied && g.granted) return;
  out += out.empty() ? "" : "; ";
  out += name;
  if (!g.detail.empty()) out += " " + g.detail;
  out += g.granted ? ": granted" : ": NOT granted (" + g.error + ")";
}

}  // namespace

std::string bytes_text(std::size_t bytes) {
  char b[32];
  if (bytes >= (std::size_t{1} << 20) && bytes % (std::size_t{1} << 20) == 0)
    std::snprintf(b, sizeof b, "%zu MiB", bytes >> 20);
  else if (bytes >= 1024)
    std::snprintf(b, sizeof b, "%zu KiB", bytes >> 10);
  else
    std::snprintf(b, sizeof b, "%zu B", bytes);
  return b;
}

bool has_capability(int cap) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("CapEff:", 0) != 0) continue;
    std::istringstream in(line.substr(7));
    unsigned long long mask = 0;
    in >> std::hex >> mask;
    return in && ((mask >> cap) & 1ull) != 0;
  }
  return geteuid() == 0;
}

bool RealtimeGrant::complete() const {
  for (const GrantItem* g :
       {&scheduler, &affinity, &memory_lock, &stack_prefault, &heap_prefault, &watchdog_scheduler})
    if (g->requested && !g->granted) return false;
  return true;
}

std::string RealtimeGrant::summary() const {
  std::string s;
  append(s, "SCHED_FIFO", scheduler, false);
  append(s, "affinity", affinity, false);
  append(s, "mlockall", memory_lock, false);
  append(s, "stack prefault", stack_prefault, false);
  append(s, "heap prefault", heap_prefault, false);
  append(s, "watchdog SCHED_FIFO", watchdog_scheduler, false);
  s += is_root ? " (uid 0)" : " (not root)";
  return s;
}

std::string RealtimeGrant::denied() const {
  std::string s;
  append(s, "SCHED_FIFO", scheduler, true);
  append(s, "affinity", affinity, true);
  append(s, "mlockall", memory_lock, true);
  append(s, "stack prefault", stack_prefault, true);
  append(s, "heap prefault", heap_prefault, true);
  append(s, "watchdog SCHED_FIFO", watchdog_scheduler, true);
  return s;
}

GrantItem lock_memory(const RealtimeSettings& s) {
  GrantItem g;
  g.requested = s.enabled && s.lock_memory;
  if (!g.requested) return g;
  g.detail = "(MCL_CURRENT|MCL_FUTURE)";
  rlimit lim{};
  getrlimit(RLIMIT_MEMLOCK, &lim);
  if (!has_capability(kCapIpcLock) && lim.rlim_cur != RLIM_INFINITY) {
    g.error = "no CAP_IPC_LOCK and RLIMIT_MEMLOCK is " + bytes_text(static_cast<std::size_t>(lim.rlim_cur)) +
              "; not locking, since MCL_FUTURE would make later allocations fail at that limit";
    return g;
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    g.error = errno_text(errno);
    return g;
  }
  g.granted = true;
  return g;
}

void unlock_memory(const GrantItem& lock) {
  if (lock.granted) munlockall();
}

GrantItem prefault_heap(const RealtimeSettings& s) {
  GrantItem g;
  g.requested = s.enabled && s.heap_prefault > 0;
  if (!g.requested) return g;
  g.detail = bytes_text(s.heap_prefault);
  // Keep what the heap has: no trimming of the top, no mmap'd chunks returned on free.
  if (mallopt(M_TRIM_THRESHOLD, -1) != 1 || mallopt(M_MMAP_MAX, 0) != 1) {
    g.error = "mallopt refused";
    return g;
  }
  auto* p = static_cast<volatile unsigned char*>(std::malloc(s.heap_prefault));
  if (p == nullptr) {
    g.error = "malloc failed";
    return g;
  }
  for (std::size_t i = 0; i < s.heap_prefault; i += kPage) p[i] = 1;
  std::free(const_cast<unsigned char*>(p));
  g.granted = true;
  return g;
}

GrantItem set_fifo_priority(int priority) {
  GrantItem g;
  g.requested = priority > 0;
  if (!g.requested) return g;
  const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
  const int p = priority < lo ? lo : priority > hi ? hi : priority;
  g.detail = std::to_string(p);
  sched_param sp{};
  sp.sched_priority = p;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc != 0) {
    g.error = errno_text(rc);
    return g;
  }
  g.granted = true;
  return g;
}

GrantItem set_cpu_affinity(int cpu) {
  GrantItem g;
  g.requested = cpu != kNoAffinity;
  if (!g.requested) return g;
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(getpid(), sizeof allowed, &allowed) != 0) {
    g.error = "sched_getaffinity: " + errno_text(errno);
    return g;
  }
  if (cpu == kLastCpu) {
    for (int c = CPU_SETSIZE - 1; c >= 0 && cpu < 0; --c)
      if (CPU_ISSET(c, &allowed)) cpu = c;
  }
  g.detail = "CPU " + std::to_string(cpu);
  if (cpu < 0 || cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &allowed)) {
    g.error = "the process may not run on that CPU";
    return g;
  }
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof one, &one);
  if (rc != 0) {
    g.error = errno_text(rc);
    return g;
  }
  g.granted = true;
  return g;
}

__attribute__((noinline)) GrantItem prefault_stack(std::size_t bytes) {
  GrantItem g;
  g.requested = bytes > 0;
  if (!g.requested) return g;
  g.detail = bytes_text(bytes);
  auto* p = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += kPage) p[i] = 0;
  p[bytes - 1] = 0;
  g.granted = true;
  return g;
}

}  // namespace tasc::realtime
