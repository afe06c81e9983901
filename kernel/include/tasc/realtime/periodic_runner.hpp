// PeriodicRunner<App>: a fixed-rate loop on an absolute schedule, with real-time set-up,
// overrun accounting, timing statistics, a lock-free hand-over ring and an I/O watchdog.
// It knows no hardware and no task: the App supplies the phases of one cycle.
//
// The schedule. Period k starts at t0 + k * period (integer nanoseconds, CLOCK_MONOTONIC);
// the cycle thread sleeps until that absolute time with clock_nanosleep(TIMER_ABSTIME),
// resuming the same sleep after EINTR. Nothing accumulates: a late wake-up or a slow cycle
// never shifts later starts.
//
// One cycle (the real-time section, between Hooks::begin and Hooks::end):
//   read     app.read(t)     HAL: drives and sensors             (watchdog deadline)
//   compute  app.compute(t)  resolve / estimate / control        (skipped after a fault)
//   write    app.write(t)    HAL: commands; zero if t.faults     (watchdog deadline)
//   publish  timing statistics; app.snapshot(t, slot) into the ring (dropped and counted
//            when full, never waits)
//
// Overruns. A cycle overruns when it ends after its period's end (t0 + (k+1) * period).
// Every overrun is counted (overruns()), flagged in its CycleTiming and reported. What
// happens next is OverrunPolicy:
//   skip (default)  the next cycle waits for the first period start after the overrun;
//                   the periods in between get no cycle and are counted (missed_periods());
//                   CycleTiming::periods_elapsed tells the App how much time passed.
//   immediate       the next cycle starts at once (its period start has passed), and so on
//                   until the loop is back on schedule: every period gets its cycle, late.
// Both keep the absolute schedule: period k always starts at t0 + k * period.
//
// The watchdog (io_deadline_ns > 0). A HAL read or write that has not returned after the
// deadline must not leave the drives running on their last command while the cycle thread
// is stuck in it. So the check runs on a separate monitor thread (SCHED_FIFO one priority
// above the cycle thread when granted): the cycle thread publishes the phase it is in and
// when it entered it (one atomic word); the monitor sleeps until that phase's deadline and,
// if the cycle thread is still in the same phase, raises the fault and calls
// app.command_zero() from the monitor thread. command_zero() must therefore be safe to call
// concurrently with a hanging read() or write() (a real HAL uses a separate channel: the
// drives' quick stop, a second bus, or a command slot the bus thread sends on its own). The
// cycle thread checks the same deadline itself when the call returns (in case the monitor
// was not scheduled in time). Faults latch: from then on compute is skipped and every write
// carries t.faults != 0, on which the App commands zero, until the runner is rebuilt.
// A read() / write() returning false raises a fault the same way.
#pragma once

#include <pthread.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <concepts>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>

#include "rt_section.hpp"
#include "rt_setup.hpp"
#include "spsc_ring.hpp"
#include "timing_stats.hpp"

namespace tasc::realtime {

enum class OverrunPolicy { skip, immediate };

inline const char* to_string(OverrunPolicy p) {
  return p == OverrunPolicy::skip ? "skip" : "immediate";
}

/// Faults raised by the runner (not by the task kernel).
enum RunnerFault : std::uint32_t {
  kRunnerFaultNone = 0,
  kFaultReadDeadline = 1u << 0,   // a HAL read did not return within the deadline
  kFaultWriteDeadline = 1u << 1,  // a HAL write did not return within the deadline
  kFaultReadFailed = 1u << 2,     // app.read() returned false
  kFaultWriteFailed = 1u << 3,    // app.write() returned false
};

inline std::string runner_faults_text(std::uint32_t faults) {
  if (faults == 0) return "none";
  std::string s;
  const auto add = [&](std::uint32_t bit, const char* name) {
    if (faults & bit) s += (s.empty() ? "" : "|") + std::string(name);
  };
  add(kFaultReadDeadline, "read deadline");
  add(kFaultWriteDeadline, "write deadline");
  add(kFaultReadFailed, "read failed");
  add(kFaultWriteFailed, "write failed");
  return s;
}

struct RunnerSettings {
  std::int64_t period_ns = 1'000'000;
  std::uint64_t periods = 0;  // stop once period `periods` is reached (0: no limit)
  std::uint64_t cycles = 0;   // stop after this many cycles (0: no limit)
  OverrunPolicy overrun = OverrunPolicy::skip;
  std::size_t ring_capacity = 4096;          // records; rounded up to a power of two
  std::int64_t io_deadline_ns = 50'000'000;  // watchdog deadline of one read or write; 0: off
  RealtimeSettings rt;
};

/// What the App sees of a cycle (and what the ring carries with each record).
struct CycleTiming {
  std::uint64_t cycle = 0;            // 0, 1, 2, ...: cycles run
  std::uint64_t period = 0;           // k: the slot of the schedule this cycle runs in
  std::uint64_t periods_elapsed = 1;  // slots since the previous cycle's (1 unless skipped)
  std::int64_t scheduled_ns = 0;      // t0 + k * period_ns
  std::int64_t start_ns = 0;          // actual start (after the wake-up)
  std::int64_t latency_ns = 0;        // start_ns - scheduled_ns
  std::int64_t read_ns = 0;           // duration of read()
  std::int64_t write_ns = 0;          // duration of write()
  std::int64_t compute_ns = 0;        // start -> end of write(): the cycle's work
  bool overrun = false;               // ended after t0 + (k + 1) * period_ns
  std::uint32_t faults = 0;           // runner faults latched so far; write() commands zero if set
};

template <class State>
struct CycleRecord {
  CycleTiming timing;
  State state;
};

/// The phases of one cycle. read/compute/write/snapshot run on the cycle thread and must
/// not allocate, lock or block; command_zero() may run on the watchdog thread while read()
/// or write() hangs. An App may also end the run itself: `bool done() const noexcept`, asked
/// on the cycle thread after each cycle (true: that cycle was the last one).
template <class A>
concept CycleApp = requires(A& a, const CycleTiming& t, typename A::State& s) {
  { a.read(t) } -> std::convertible_to<bool>;
  a.compute(t);
  { a.write(t) } -> std::convertible_to<bool>;
  a.command_zero();
  a.snapshot(t, s);
};

/// The first watchdog or I/O fault of a run.
struct FaultEvent {
  std::uint32_t fault = 0;
  std::uint64_t cycle = 0;
  std::int64_t phase_start_ns = 0;  // when the read / write began
  std::int64_t detected_ns = 0;     // when the fault was raised
  bool by_monitor = false;          // raised by the watchdog thread (the cycle thread was stuck)
};

struct RunnerReport {
  RealtimeGrant grant;
  std::int64_t period_ns = 0, t0_ns = 0, io_deadline_ns = 0;
  OverrunPolicy policy = OverrunPolicy::skip;
  std::uint64_t cycles = 0, periods = 0;  // cycles run, schedule slots passed
  std::uint64_t overruns = 0, missed_periods = 0;
  TimingSummary latency, compute;
  std::uint64_t ring_capacity = 0, ring_pushed = 0, ring_dropped = 0;
  std::uint32_t faults = 0;
  FaultEvent first_fault;
};

template <CycleApp App, class Hooks = DefaultCycleHooks>
class PeriodicRunner {
 public:
  using State = typename App::State;
  using Record = CycleRecord<State>;

  PeriodicRunner(App& app, const RunnerSettings& s) : app_(app), s_(s), ring_(s.ring_capacity) {
    if (s.period_ns <= 0) throw std::invalid_argument("PeriodicRunner: the period must be > 0");
    if (s.io_deadline_ns < 0) throw std::invalid_argument("PeriodicRunner: the I/O deadline must be >= 0");
    if (s.rt.stack_prefault + (std::size_t{64} << 10) > s.rt.stack_size)
      throw std::invalid_argument("PeriodicRunner: the stack prefault must leave 64 KiB of the stack");
  }
  PeriodicRunner(const PeriodicRunner&) = delete;
  PeriodicRunner& operator=(const PeriodicRunner&) = delete;
  ~PeriodicRunner() {
    if (started_ && !joined_) {
      request_stop();
      if (prepared_ && !released_) {  // prepared, never started: let the threads see the stop
        released_ = true;
        go_.store(true, std::memory_order_release);
        go_.notify_all();
      }
      try {
        wait();
      } catch (...) {
      }
    }
  }

  /// Set-up (memory lock, heap prefault, the cycle and watchdog threads with their
  /// scheduling), then the first cycle is scheduled one period from now. Returns once the
  /// cycle thread runs. Prints one line on stderr if something requested was not granted.
  void start() {
    prepare();
    start_at(0);
  }

  /// start() in two steps, so that slow set-up does not fall between the last command of a
  /// phase before the loop and the loop's first (a bus must not fall silent): prepare()
  /// does the set-up and returns with the threads waiting; start_at(t0) lets them go with
  /// period 0 at t0 (CLOCK_MONOTONIC; 0: one period from now). A t0 already past runs
  /// period 0 at once, and the schedule stays t0 + k * period.
  void prepare() {
    if (started_) throw std::logic_error("PeriodicRunner: start() twice");
    started_ = true;
    grant_.is_root = geteuid() == 0;
    grant_.memory_lock = lock_memory(s_.rt);
    grant_.heap_prefault = prefault_heap(s_.rt);
    const bool watchdog = s_.io_deadline_ns > 0;
    if (watchdog && !spawn(monitor_thread_, &PeriodicRunner::monitor_entry, std::size_t{256} << 10)) {
      joined_ = true;
      unlock_memory(grant_.memory_lock);
      throw std::runtime_error("PeriodicRunner: cannot create the watchdog thread");
    }
    if (!spawn(cycle_thread_, &PeriodicRunner::cycle_entry, s_.rt.stack_size)) {
      stop_monitor();
      go_.store(true, std::memory_order_release);
      go_.notify_all();
      if (watchdog) pthread_join(monitor_thread_, nullptr);
      joined_ = true;
      unlock_memory(grant_.memory_lock);
      throw std::runtime_error("PeriodicRunner: cannot create the cycle thread");
    }
    for (int r; (r = ready_.load(std::memory_order_acquire)) < (watchdog ? 2 : 1);)
      ready_.wait(r, std::memory_order_acquire);
    if (s_.rt.warn && s_.rt.enabled) {
      const std::string denied = grant_.denied();
      if (!denied.empty())
        std::fprintf(stderr, "tasc realtime: running without part of the real-time set-up: %s%s\n",
                     denied.c_str(), grant_.is_root ? "" : " (not root)");
    }
    prepared_ = true;
  }

  void start_at(std::int64_t t0_ns) {
    if (!prepared_ || released_)
      throw std::logic_error("PeriodicRunner: start_at() without prepare(), or twice");
    released_ = true;
    requested_t0_ = t0_ns;
    go_.store(true, std::memory_order_release);
    go_.notify_all();
  }

  /// Joins the threads (after the limits are reached or request_stop()); rethrows an
  /// exception that escaped the App on the cycle thread.
  void wait() {
    if (!started_ || joined_) return;
    if (prepared_ && !released_) throw std::logic_error("PeriodicRunner: wait() before start_at()");
    pthread_join(cycle_thread_, nullptr);
    stop_monitor();  // wakes it from its sleep: the run ends when the cycles are done
    if (s_.io_deadline_ns > 0) pthread_join(monitor_thread_, nullptr);
    joined_ = true;
    unlock_memory(grant_.memory_lock);
    if (error_) std::rethrow_exception(error_);
  }

  RunnerReport run() {
    start();
    wait();
    return report();
  }

  /// Any thread (also a signal handler): the loop ends before its next cycle.
  void request_stop() noexcept { stop_.store(true, std::memory_order_release); }
  bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }

  // ----- live state, any thread ------------------------------------------------------------
  SpscRing<Record>& ring() noexcept { return ring_; }
  const TimingHistogram& latency() const noexcept { return latency_; }
  const TimingHistogram& compute_time() const noexcept { return compute_; }
  std::uint64_t cycles() const noexcept { return cycles_.load(std::memory_order_acquire); }
  std::uint64_t overruns() const noexcept { return overruns_.load(std::memory_order_relaxed); }
  std::uint64_t missed_periods() const noexcept { return missed_.load(std::memory_order_relaxed); }
  std::uint32_t faults() const noexcept { return faults_.load(std::memory_order_acquire); }
  /// Start of period 0 (valid once start() returned and the first cycle began).
  std::int64_t t0_ns() const noexcept { return t0_.load(std::memory_order_acquire); }
  const RunnerSettings& settings() const noexcept { return s_; }
  /// What the set-up got (complete once start() returned).
  const RealtimeGrant& grant() const noexcept { return grant_; }

  RunnerReport report() const {
    RunnerReport r;
    r.grant = grant_;
    r.period_ns = s_.period_ns;
    r.t0_ns = t0_ns();
    r.io_deadline_ns = s_.io_deadline_ns;
    r.policy = s_.overrun;
    r.cycles = cycles();
    r.periods = periods_.load(std::memory_order_acquire);
    r.overruns = overruns();
    r.missed_periods = missed_periods();
    r.latency = latency_.summary();
    r.compute = compute_.summary();
    r.ring_capacity = ring_.capacity();
    r.ring_pushed = ring_.pushed();
    r.ring_dropped = ring_.dropped();
    r.faults = faults();
    if (event_ready_.load(std::memory_order_acquire)) r.first_fault = event_;
    return r;
  }

 private:
  enum Phase : std::uint64_t { kIdle = 0, kRead = 1, kCompute = 2, kWrite = 3 };
  static std::uint64_t encode(std::int64_t ns, Phase p) noexcept {
    return (static_cast<std::uint64_t>(ns) << 2) | p;
  }

  bool spawn(pthread_t& thread, void* (*entry)(void*), std::size_t stack) {
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    if (stack > 0) pthread_attr_setstacksize(&attr, stack);
    const int rc = pthread_create(&thread, &attr, entry, this);
    pthread_attr_destroy(&attr);
    return rc == 0;
  }

  void signal_ready() {
    ready_.fetch_add(1, std::memory_order_acq_rel);
    ready_.notify_all();
    while (!go_.load(std::memory_order_acquire)) go_.wait(false, std::memory_order_acquire);
  }

  // Raised by the cycle thread or by the monitor; the first one is recorded.
  void raise(std::uint32_t fault, std::int64_t phase_start, std::int64_t detected, bool by_monitor) noexcept {
    const std::uint32_t before = faults_.fetch_or(fault, std::memory_order_acq_rel);
    if ((before & fault) == fault) return;
    if (!event_claimed_.exchange(true, std::memory_order_acq_rel)) {
      event_.fault = fault;
      event_.cycle = cycles_.load(std::memory_order_relaxed);
      event_.phase_start_ns = phase_start;
      event_.detected_ns = detected;
      event_.by_monitor = by_monitor;
      event_ready_.store(true, std::memory_order_release);
    }
    app_.command_zero();
  }

  bool app_done() const noexcept {
    if constexpr (requires(const App& a) {
                    { a.done() } -> std::convertible_to<bool>;
                  })
      return app_.done();
    else
      return false;
  }

  static void* cycle_entry(void* self) {
    static_cast<PeriodicRunner*>(self)->cycle_thread();
    return nullptr;
  }
  static void* monitor_entry(void* self) {
    static_cast<PeriodicRunner*>(self)->monitor_thread();
    return nullptr;
  }

  void cycle_thread() {
    if (s_.rt.enabled) {
      grant_.scheduler = set_fifo_priority(s_.rt.priority);
      grant_.affinity = set_cpu_affinity(s_.rt.cpu);
      grant_.stack_prefault = prefault_stack(s_.rt.stack_prefault);
    }
    signal_ready();
    try {
      loop();
    } catch (...) {
      error_ = std::current_exception();
    }
    phase_.store(encode(monotonic_ns(), kIdle), std::memory_order_release);
    finished_.store(true, std::memory_order_release);
  }

  void loop() {
    const std::int64_t T = s_.period_ns, deadline = s_.io_deadline_ns;
    const std::int64_t t0 = requested_t0_ != 0 ? requested_t0_ : monotonic_ns() + T;
    t0_.store(t0, std::memory_order_release);
    std::uint64_t k = 0, cycle = 0, previous = 0;
    CycleTiming& t = timing_;
    while (!stop_.load(std::memory_order_acquire) && !app_done()) {
      if (s_.periods != 0 && k >= s_.periods) break;
      if (s_.cycles != 0 && cycle >= s_.cycles) break;
      const std::int64_t scheduled = t0 + static_cast<std::int64_t>(k) * T;
      sleep_until_ns(scheduled);
      const std::int64_t start = monotonic_ns();
      Hooks::begin(cycle);
      t = CycleTiming{};
      t.cycle = cycle;
      t.period = k;
      t.periods_elapsed = cycle == 0 ? 1 : k - previous;
      t.scheduled_ns = scheduled;
      t.start_ns = start;
      t.latency_ns = start - scheduled;
      t.faults = faults_.load(std::memory_order_acquire);

      // read
      phase_.store(encode(start, kRead), std::memory_order_release);
      const bool read_ok = app_.read(t);
      const std::int64_t read_end = monotonic_ns();
      phase_.store(encode(read_end, kCompute), std::memory_order_release);
      t.read_ns = read_end - start;
      std::uint32_t raised = read_ok ? 0u : std::uint32_t{kFaultReadFailed};
      if (deadline > 0 && t.read_ns > deadline) raised |= kFaultReadDeadline;
      if (raised) raise(raised, start, read_end, false);
      t.faults = faults_.load(std::memory_order_acquire);

      // compute
      if (t.faults == 0) app_.compute(t);

      // write
      const std::int64_t write_start = monotonic_ns();
      phase_.store(encode(write_start, kWrite), std::memory_order_release);
      t.faults = faults_.load(std::memory_order_acquire);
      const bool write_ok = app_.write(t);
      const std::int64_t end = monotonic_ns();
      phase_.store(encode(end, kIdle), std::memory_order_release);
      t.write_ns = end - write_start;
      raised = write_ok ? 0u : std::uint32_t{kFaultWriteFailed};
      if (deadline > 0 && t.write_ns > deadline) raised |= kFaultWriteDeadline;
      if (raised) raise(raised, write_start, end, false);
      // A fault raised while this write was under way (the watchdog, during a hang): the
      // write that just returned may have sent the old command; zero it again.
      if (const std::uint32_t now_faults = faults_.load(std::memory_order_acquire); now_faults != t.faults) {
        app_.command_zero();
        t.faults = now_faults;
      }

      // publish
      t.compute_ns = end - start;
      t.overrun = end > scheduled + T;
      latency_.record(t.latency_ns);
      compute_.record(t.compute_ns);
      if (t.overrun)
        overruns_.store(overruns_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      if (Record* slot = ring_.claim()) {
        slot->timing = t;
        app_.snapshot(t, slot->state);
        ring_.commit();
      }

      // the next slot
      previous = k;
      ++cycle;
      ++k;
      if (s_.overrun == OverrunPolicy::skip) {
        const std::int64_t now = monotonic_ns();
        if (t0 + static_cast<std::int64_t>(k) * T <= now) {
          const auto next = static_cast<std::uint64_t>((now - t0) / T) + 1;
          missed_.store(missed_.load(std::memory_order_relaxed) + (next - k), std::memory_order_relaxed);
          k = next;
        }
      }
      cycles_.store(cycle, std::memory_order_release);
      periods_.store(k, std::memory_order_release);
      Hooks::end(cycle - 1);
    }
  }

  void monitor_thread() {
    if (s_.rt.enabled && s_.rt.priority > 0) {
      const int cycle_priority = s_.rt.priority;
      grant_.watchdog_scheduler = set_fifo_priority(cycle_priority >= 99 ? 99 : cycle_priority + 1);
    }
    signal_ready();
    const std::int64_t D = s_.io_deadline_ns;
    std::uint64_t tripped = ~std::uint64_t{0};
    while (!monitor_stop_.load(std::memory_order_acquire)) {
      const std::uint64_t w = phase_.load(std::memory_order_acquire);
      const auto phase = static_cast<Phase>(w & 3u);
      const auto since = static_cast<std::int64_t>(w >> 2);
      const std::int64_t now = monotonic_ns();
      if ((phase == kRead || phase == kWrite) && w != tripped) {
        const std::int64_t due = since + D;
        if (now >= due) {
          if (phase_.load(std::memory_order_acquire) == w) {  // still in the same call
            tripped = w;
            raise(phase == kRead ? kFaultReadDeadline : kFaultWriteDeadline, since, now, true);
          }
          continue;
        }
        monitor_sleep_until(due < now + D ? due : now + D);
        continue;
      }
      monitor_sleep_until(now + D);  // at most D: a phase starting now is still seen before its due time
    }
  }

  // The monitor's sleep ends at `until_ns` (CLOCK_MONOTONIC, the clock of steady_clock and
  // of monotonic_ns) or at stop_monitor(), whichever comes first: with a long deadline the
  // monitor must not keep a finished run waiting. Only the monitor and the thread in wait()
  // (or start()) take this mutex, never the cycle thread.
  void monitor_sleep_until(std::int64_t until_ns) {
    std::unique_lock lock(monitor_mutex_);
    const auto until = std::chrono::steady_clock::time_point(std::chrono::nanoseconds(until_ns));
    monitor_wake_.wait_until(lock, until, [this] { return monitor_stop_.load(std::memory_order_acquire); });
  }

  void stop_monitor() {
    {
      std::lock_guard lock(monitor_mutex_);
      monitor_stop_.store(true, std::memory_order_release);
    }
    monitor_wake_.notify_all();
  }

  App& app_;
  const RunnerSettings s_;
  SpscRing<Record> ring_;
  TimingHistogram latency_, compute_;
  CycleTiming timing_;
  RealtimeGrant grant_;
  pthread_t cycle_thread_{}, monitor_thread_{};
  bool started_ = false, joined_ = false, prepared_ = false, released_ = false;
  std::int64_t requested_t0_ = 0;  // written before go_ is released, read after
  std::exception_ptr error_;
  std::atomic<int> ready_{0};
  std::atomic<bool> go_{false}, stop_{false}, monitor_stop_{false}, finished_{false};
  std::atomic<std::uint64_t> phase_{0};
  std::atomic<std::uint64_t> cycles_{0}, periods_{0}, overruns_{0}, missed_{0};
  std::atomic<std::int64_t> t0_{0};
  std::atomic<std::uint32_t> faults_{0};
  std::atomic<bool> event_claimed_{false}, event_ready_{false};
  FaultEvent event_;
  std::mutex monitor_mutex_;
  std::condition_variable monitor_wake_;
};

}  // namespace tasc::realtime
