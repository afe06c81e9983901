// The real-time path does not allocate: the RoSta closed loop of `tasc run` (simulated drives
// and sensors read, kernel step, commands written, timing statistics, ring hand-over) runs in
// the periodic runner for more than 10 000 cycles after a warm-up, with the heap-allocation
// counter of tests/support active on the cycle thread around every cycle's real-time
// section. Any malloc / calloc / realloc / free / new / delete there fails the test. A second
// run with one deliberate allocation in the section proves that the counter sees it.
#include <gtest/gtest.h>
#include <tasc/loop/closed_loop.hpp>

#include <rosta/rosta.hpp>

#include <atomic>
#include <cstdio>
#include <new>

#include <tasc/realtime/allocation_counter.hpp>

#include <support/stop_test_hardware.hpp>

namespace {

using tasc::loop::ClosedLoop;
using tasc::loop::RunResult;
using tasc::loop::RunSettings;
using tasc::realtime::AllocationGuard;
using Rosta = tasc::tasks::rosta::Task;

constexpr std::uint64_t kWarmup = 200;

std::atomic<long> g_allocations{0}, g_deallocations{0};
std::atomic<std::uint64_t> g_counted_cycles{0};
std::atomic<bool> g_allocate_once{false};

// The guard lives on the cycle thread from Hooks::begin to Hooks::end of each cycle
// (trivial thread-local storage: no TLS constructor, nothing allocated).
alignas(AllocationGuard) thread_local unsigned char t_guard[sizeof(AllocationGuard)];
thread_local bool t_active = false;

struct CountingHooks {
  static void begin(std::uint64_t cycle) noexcept {
    if (cycle < kWarmup) return;
    new (t_guard) AllocationGuard;
    t_active = true;
  }
  static void end(std::uint64_t) noexcept {
    if (!t_active) return;
    auto* g = std::launder(reinterpret_cast<AllocationGuard*>(t_guard));
    if (g_allocate_once.exchange(false)) {  // the positive control: an allocation in the section
      int* volatile p = new int(1);
      delete p;
    }
    const auto c = g->counts();
    g_allocations += c.allocations;
    g_deallocations += c.deallocations;
    ++g_counted_cycles;
    g->~AllocationGuard();
    t_active = false;
  }
};

RunSettings realtime_settings() {
  RunSettings s;  // the RoSta task, as `tasc run`
  s.realtime = true;
  s.rate = 2000;  // 2 kHz: 13 001 periods in 6.5 s
  s.seconds = 6.5;
  s.log_rate = 100;
  s.rt.warn = false;
  return s;
}

TEST(RealtimeNoAllocation, ClosedLoopCyclesDoNotTouchTheHeap) {
  g_allocations = 0;
  g_deallocations = 0;
  g_counted_cycles = 0;
  ClosedLoop<Rosta> loop(realtime_settings());
  const RunResult r = loop.run_realtime<CountingHooks>();
  const std::uint64_t counted = g_counted_cycles.load();
  std::printf("[ info ] %llu cycles counted after %llu warm-up cycles, %llu missed periods\n",
              static_cast<unsigned long long>(counted), static_cast<unsigned long long>(kWarmup),
              static_cast<unsigned long long>(r.realtime.report.missed_periods));
  ASSERT_TRUE(r.realtime.enabled);
  ASSERT_GE(counted, 10'000u) << "too few cycles ran to make the claim (machine too loaded?)";
  EXPECT_EQ(counted + kWarmup, r.realtime.report.cycles);
  EXPECT_EQ(g_allocations.load(), 0) << "the real-time cycle allocated";
  EXPECT_EQ(g_deallocations.load(), 0) << "the real-time cycle freed memory";
  EXPECT_EQ(r.faults, 0u);
  EXPECT_EQ(r.realtime.report.faults, 0u);
}

// The measurements' health (health.hpp) is collected in the cycle too: invalid intervals beyond
// the 16 kept, ages of a delayed camera, stale readings.
TEST(RealtimeNoAllocation, MeasurementHealthIsCollectedWithoutTheHeap) {
  g_allocations = 0;
  g_deallocations = 0;
  g_counted_cycles = 0;
  RunSettings s = realtime_settings();
  s.seconds = 3;  // 6001 periods at 2 kHz
  for (int k = 0; k < 20; ++k) s.blackouts.push_back({{"d"}, 0.1 * k + 0.2, 0.1 * k + 0.25});
  s.sensor_timing.push_back({{"b"}, 30.0, 0.040});
  ClosedLoop<Rosta> loop(s);
  const RunResult r = loop.run_realtime<CountingHooks>();
  ASSERT_GE(g_counted_cycles.load(), 5'000u) << "too few cycles ran to make the claim (machine too loaded?)";
  EXPECT_EQ(g_allocations.load(), 0) << "the real-time cycle allocated";
  EXPECT_EQ(g_deallocations.load(), 0) << "the real-time cycle freed memory";
  ASSERT_EQ(r.measurements.size(), static_cast<size_t>(Rosta::nz));
  const auto& d = r.measurements[7];
  ASSERT_EQ(d.name, "d.range");
  // 20 blackouts of 50 ms: 16 kept, the rest counted (exactly 4 unless a stall of the loaded
  // machine skipped a whole blackout or gap; the fast loop's test counts them exactly).
  EXPECT_EQ(d.invalid.size(), 16u);
  EXPECT_GE(d.more_intervals, 1u);
  EXPECT_LE(d.more_intervals, 4u);
  EXPECT_EQ(d.valid_cycles + d.invalid_cycles, r.realtime.report.cycles);
  EXPECT_GT(r.measurements[3].max_age, 0.04) << "b.u: the camera's latency";
  EXPECT_GT(r.measurements[3].stale_cycles, 0u) << "b.u: until the kernel's history reaches back";
}

// The stop on request (kernel/loop stop.hpp) in the cycle: reading the requests, the ramp to
// zero, then quick stop on a second request, the loop's end: no allocation either.
TEST(RealtimeNoAllocation, StopRequestRampAndQuickStopDoNotTouchTheHeap) {
  g_allocations = 0;
  g_deallocations = 0;
  g_counted_cycles = 0;
  RunSettings s = realtime_settings();
  tasc::test::StopTestSim::reset();
  s.stop_requests = &tasc::test::StopTestSim::requests;
  s.stop_signal = &tasc::test::StopTestSim::signal;
  tasc::test::StopTestSim::raise[0] = {1.0, 1};  // simulated time: period 2000 at 2 kHz
  tasc::test::StopTestSim::raise[1] = {1.4, 2};  // during the 0.5 s ramp
  ClosedLoop<Rosta> loop(s, &tasc::test::open_stop_test_sim);
  const RunResult r = loop.run_realtime<CountingHooks>();
  ASSERT_TRUE(r.stop.requested);
  EXPECT_TRUE(r.stop.quick);
  EXPECT_TRUE(tasc::test::StopTestSim::quick_stop_seen);
  EXPECT_LT(r.realtime.report.cycles, 13'001u) << "the loop did not end with the stop";
  EXPECT_GE(g_counted_cycles.load(), 1u);
  EXPECT_EQ(g_counted_cycles.load() + kWarmup, r.realtime.report.cycles);
  EXPECT_EQ(g_allocations.load(), 0) << "the real-time cycle allocated";
  EXPECT_EQ(g_deallocations.load(), 0) << "the real-time cycle freed memory";
}

TEST(RealtimeNoAllocation, TheCounterSeesAnAllocationInTheCycle) {
  g_allocations = 0;
  g_deallocations = 0;
  g_counted_cycles = 0;
  g_allocate_once = true;
  RunSettings s = realtime_settings();
  s.seconds = 0.5;
  ClosedLoop<Rosta> loop(s);
  (void)loop.run_realtime<CountingHooks>();
  EXPECT_FALSE(g_allocate_once.load()) << "the control allocation did not run";
  EXPECT_GE(g_allocations.load(), 1);
  EXPECT_GE(g_deallocations.load(), 1);
}

}  // namespace
