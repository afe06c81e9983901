// The I/O watchdog: a HAL read or write that hangs gets the drives commanded to zero and a
// fault raised within the deadline, by the watchdog thread, while the cycle thread is still
// stuck in the call; afterwards every write commands zero and control stays off. A read that
// only takes long (but less than the deadline) never trips it.
#include <gtest/gtest.h>
#include <tasc/realtime/periodic_runner.hpp>

#include <chrono>
#include <cstdio>
#include <thread>

#include "runner_test_app.hpp"

namespace {

using namespace tasc::realtime;
using tasc::test::TestApp;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kDeadline = 20 * kMs;
// How late after the deadline the zero may come on a loaded machine (the watchdog thread's
// wake-up latency). Against a hang that lasts until the test releases it (seconds).
constexpr std::int64_t kSlack = 150 * kMs;
constexpr std::uint64_t kHangCycle = 20;

RunnerSettings settings() {
  RunnerSettings s;
  s.period_ns = kMs;
  s.io_deadline_ns = kDeadline;
  s.ring_capacity = 4096;
  s.rt.warn = false;
  return s;
}

template <class Pred>
bool wait_for(Pred pred, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

struct HangResult {
  bool hung = false, zeroed = false, still_hanging_when_zeroed = false;
  double drive_while_hanging = -1;
  std::int64_t zero_after_ns = -1;  // command_zero() time minus the start of the hanging call
};

HangResult hang_and_watch(TestApp& app, PeriodicRunner<TestApp>& runner) {
  HangResult h;
  runner.start();
  h.hung = wait_for([&] { return app.hanging.load(); }, std::chrono::milliseconds(5000));
  if (h.hung) {
    h.zeroed = wait_for([&] { return app.zero_at_ns.load() != 0; }, std::chrono::milliseconds(3000));
    h.still_hanging_when_zeroed = app.hanging.load();
    h.drive_while_hanging = app.drive.load();
    h.zero_after_ns = app.zero_at_ns.load() - app.hang_started_ns.load();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the hang goes on meanwhile
  app.release_hang();
  return h;
}

TEST(Watchdog, HangingReadGetsZeroCommandsAndAFaultWithinTheDeadline) {
  TestApp app(200);
  app.hang_read_at = kHangCycle;
  RunnerSettings s = settings();
  s.cycles = 60;
  PeriodicRunner<TestApp> runner(app, s);
  const HangResult h = hang_and_watch(app, runner);
  runner.wait();
  const RunnerReport rep = runner.report();

  ASSERT_TRUE(h.hung);
  ASSERT_TRUE(h.zeroed) << "no zero command while the read hung";
  EXPECT_TRUE(h.still_hanging_when_zeroed);  // the cycle thread could not have done it
  EXPECT_EQ(h.drive_while_hanging, 0.0);
  // Not before the deadline, and within it plus the watchdog's wake-up.
  EXPECT_GE(h.zero_after_ns, kDeadline);
  EXPECT_LE(h.zero_after_ns, kDeadline + kSlack);
  std::printf("[ info ] zero %.3f ms after the read began (deadline %.0f ms)\n", h.zero_after_ns / 1e6,
              kDeadline / 1e6);

  EXPECT_TRUE(rep.faults & kFaultReadDeadline);
  EXPECT_EQ(rep.first_fault.fault, static_cast<std::uint32_t>(kFaultReadDeadline));
  EXPECT_TRUE(rep.first_fault.by_monitor);
  EXPECT_EQ(rep.first_fault.cycle, kHangCycle);  // no false alarm before the hang
  EXPECT_GE(rep.first_fault.detected_ns - rep.first_fault.phase_start_ns, kDeadline);
  // After the hang: no control, every write zero, until the end.
  EXPECT_EQ(app.computed.load(), kHangCycle);
  EXPECT_EQ(app.compute_after_fault.load(), 0u);
  EXPECT_EQ(app.nonzero_after_fault.load(), 0u);
  EXPECT_EQ(app.drive.load(), 0.0);
  EXPECT_EQ(rep.cycles, 60u);
  for (std::uint64_t c = kHangCycle; c < 60; ++c) EXPECT_NE(app.timing[c].faults, 0u) << c;
  for (std::uint64_t c = 0; c < kHangCycle; ++c) EXPECT_EQ(app.timing[c].faults, 0u) << c;
}

TEST(Watchdog, HangingWriteGetsZeroCommandsAndAFault) {
  TestApp app(200);
  app.hang_write_at = kHangCycle;
  RunnerSettings s = settings();
  s.cycles = 40;
  PeriodicRunner<TestApp> runner(app, s);
  const HangResult h = hang_and_watch(app, runner);
  runner.wait();
  const RunnerReport rep = runner.report();
  ASSERT_TRUE(h.hung);
  ASSERT_TRUE(h.zeroed);
  EXPECT_TRUE(h.still_hanging_when_zeroed);
  EXPECT_EQ(h.drive_while_hanging, 0.0);  // it had the cycle's non-zero command before
  EXPECT_GE(h.zero_after_ns, kDeadline);
  EXPECT_LE(h.zero_after_ns, kDeadline + kSlack);
  EXPECT_EQ(rep.first_fault.fault, static_cast<std::uint32_t>(kFaultWriteDeadline));
  EXPECT_TRUE(rep.first_fault.by_monitor);
  EXPECT_EQ(rep.first_fault.cycle, kHangCycle);
  EXPECT_EQ(app.computed.load(), kHangCycle + 1);  // the hanging cycle had computed
  EXPECT_EQ(app.nonzero_after_fault.load(), 0u);
  EXPECT_EQ(app.drive.load(), 0.0);
  EXPECT_EQ(runner_faults_text(rep.faults), "write deadline");
}

TEST(Watchdog, SlowButTimelyReadsDoNotTripIt) {
  TestApp app(400);
  app.read_sleep_ns = 2 * kMs;  // a slow bus: 2 ms per read, deadline 20 ms
  RunnerSettings s = settings();
  s.period_ns = 5 * kMs;
  s.cycles = 300;
  PeriodicRunner<TestApp> runner(app, s);
  const RunnerReport rep = runner.run();
  EXPECT_EQ(rep.cycles, 300u);
  EXPECT_EQ(rep.faults, 0u) << runner_faults_text(rep.faults);
  EXPECT_EQ(app.zero_calls.load(), 0u);
  EXPECT_EQ(app.computed.load(), 300u);
}

TEST(Watchdog, OffWhenTheDeadlineIsZero) {
  EXPECT_EQ(RunnerSettings{}.io_deadline_ns, 50 * kMs);  // the documented default
  TestApp app(100);
  app.read_sleep_ns = 60 * kMs;  // longer than the default deadline (50 ms)
  RunnerSettings s = settings();
  s.period_ns = 80 * kMs;
  s.io_deadline_ns = 0;
  s.cycles = 5;
  PeriodicRunner<TestApp> runner(app, s);
  const RunnerReport rep = runner.run();
  EXPECT_EQ(rep.faults, 0u);
  EXPECT_EQ(rep.grant.watchdog_scheduler.requested, false);
  EXPECT_EQ(app.computed.load(), 5u);
}

TEST(Watchdog, ARunEndsWhenItsCyclesAreDoneWhateverTheDeadline) {
  // The watchdog thread sleeps up to one deadline between its checks; it used to be woken by
  // nothing, so wait() waited out a long deadline after the last cycle (`tasc run --seconds
  // 0.05 --watchdog 10` took 10 s). 5 cycles of 1 ms against a 40 s deadline must end long
  // before the deadline: 20 s of margin (a 5 ms run) for a loaded machine.
  TestApp app(16);
  RunnerSettings s = settings();
  s.io_deadline_ns = 40'000 * kMs;
  s.cycles = 5;
  PeriodicRunner<TestApp> runner(app, s);
  const auto t0 = std::chrono::steady_clock::now();
  const RunnerReport rep = runner.run();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rep.cycles, 5u);
  EXPECT_EQ(rep.faults, 0u) << runner_faults_text(rep.faults);
  EXPECT_LT(seconds, 20.0) << "the run waited for the watchdog's deadline";
}

}  // namespace
