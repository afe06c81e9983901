// A PeriodicRunner App for the tests: records what every cycle saw (preallocated, no
// allocation in the cycle), with optional busy work, a deliberately slow cycle, a failing
// read, and a "drive" that receives the commands (and command_zero()) with time stamps.
#pragma once

#include <tasc/realtime/periodic_runner.hpp>

#include <time.h>
#include <atomic>
#include <cstdint>
#include <vector>

namespace tasc::test {

inline void busy_for_ns(std::int64_t ns) {
  const std::int64_t until = realtime::monotonic_ns() + ns;
  while (realtime::monotonic_ns() < until) {
  }
}

inline void sleep_for_ns(std::int64_t ns) {
  realtime::sleep_until_ns(realtime::monotonic_ns() + ns);
}

struct TestApp {
  struct State {
    std::uint64_t cycle = 0;
    std::int64_t app_start_ns = 0;
  };

  explicit TestApp(std::size_t max_cycles)
      : timing(max_cycles), app_start(max_cycles, 0), app_end(max_cycles, 0) {}

  // ----- configuration --------------------------------------------------------------------
  std::int64_t busy_ns = 0;          // busy work in compute, every cycle
  std::uint64_t slow_cycle = ~0ull;  // this cycle sleeps `slow_ns` in compute
  std::int64_t slow_ns = 0;
  std::uint64_t fail_read_at = ~0ull;   // read() returns false from this cycle on
  std::uint64_t hang_read_at = ~0ull;   // read() blocks until release_hang()
  std::uint64_t hang_write_at = ~0ull;  // write() blocks until release_hang()
  std::int64_t read_sleep_ns = 0;       // every read takes this long (sleeping)

  // ----- what happened ----------------------------------------------------------------------
  std::vector<realtime::CycleTiming> timing;     // complete, per cycle (from snapshot())
  std::vector<std::int64_t> app_start, app_end;  // our own clock: read() entry, write() exit
  std::atomic<std::uint64_t> computed{0}, written{0}, zero_calls{0};
  std::atomic<std::uint64_t> compute_after_fault{0}, nonzero_after_fault{0};
  std::atomic<double> drive{0.0};           // the command the "drive" runs on
  std::atomic<std::int64_t> zero_at_ns{0};  // first command_zero()
  std::atomic<std::int64_t> hang_started_ns{0};
  std::atomic<bool> hanging{false}, released{false};
  double command = 0;

  void release_hang() { released.store(true, std::memory_order_release); }

  bool read(const realtime::CycleTiming& t) {
    if (t.cycle < app_start.size()) app_start[t.cycle] = realtime::monotonic_ns();
    if (read_sleep_ns > 0) sleep_for_ns(read_sleep_ns);
    if (t.cycle == hang_read_at) hang();
    return t.cycle < fail_read_at;
  }
  void compute(const realtime::CycleTiming& t) {
    computed.fetch_add(1, std::memory_order_relaxed);
    if (t.faults) compute_after_fault.fetch_add(1, std::memory_order_relaxed);
    if (busy_ns > 0) busy_for_ns(busy_ns);
    if (t.cycle == slow_cycle) sleep_for_ns(slow_ns);
    command = 1.0;
  }
  bool write(const realtime::CycleTiming& t) {
    if (t.cycle == hang_write_at) {
      drive.store(command, std::memory_order_release);  // the bus got the command, then hangs
      hang();
    }
    const double c = t.faults ? 0.0 : command;
    if (t.faults && c != 0.0) nonzero_after_fault.fetch_add(1, std::memory_order_relaxed);
    drive.store(c, std::memory_order_release);
    if (t.cycle < app_end.size()) app_end[t.cycle] = realtime::monotonic_ns();
    written.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  void command_zero() noexcept {
    drive.store(0.0, std::memory_order_release);
    std::int64_t expected = 0;
    zero_at_ns.compare_exchange_strong(expected, realtime::monotonic_ns());
    zero_calls.fetch_add(1, std::memory_order_relaxed);
  }
  // Called with the cycle's complete timing (as long as the ring has room: size it).
  void snapshot(const realtime::CycleTiming& t, State& s) {
    if (t.cycle < timing.size()) timing[t.cycle] = t;
    s.cycle = t.cycle;
    s.app_start_ns = t.cycle < app_start.size() ? app_start[t.cycle] : 0;
  }

 private:
  void hang() {
    hang_started_ns.store(realtime::monotonic_ns(), std::memory_order_release);
    hanging.store(true, std::memory_order_release);
    while (!released.load(std::memory_order_acquire)) sleep_for_ns(1'000'000);
    hanging.store(false, std::memory_order_release);
  }
};

}  // namespace tasc::test
