// PeriodicRunner: the absolute schedule does not drift, overruns are counted and handled as
// the policy says (skip and immediate), a failing read stops the drives, stop on request,
// and without the rights the loop runs anyway and says so once.
#include <grp.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <tasc/realtime/periodic_runner.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "runner_test_app.hpp"

namespace {

using namespace tasc::realtime;
using tasc::test::TestApp;

constexpr std::int64_t kMs = 1'000'000;

RunnerSettings settings(std::int64_t period_ns, std::uint64_t cycles) {
  RunnerSettings s;
  s.period_ns = period_ns;
  s.cycles = cycles;
  s.ring_capacity = 8192;  // every record fits: TestApp records the timing in snapshot()
  s.rt.warn = false;
  return s;
}

std::int64_t median_of(std::vector<std::int64_t> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(PeriodicRunner, AbsoluteScheduleDoesNotDrift) {
  // 3000 cycles at 1 kHz, each with 200 us of work: a loop that slept one period after its
  // work (a relative schedule) would run at a 1.2 ms period, 20 % slow.
  constexpr std::uint64_t n = 3000;
  constexpr std::int64_t T = kMs;
  TestApp app(n);
  app.busy_ns = 200'000;
  PeriodicRunner<TestApp> runner(app, settings(T, n));
  const RunnerReport rep = runner.run();
  ASSERT_EQ(rep.cycles, n);
  const std::int64_t t0 = rep.t0_ns;

  // The k-th scheduled start is exactly t0 + k * period, and no cycle began early (by our
  // own clock, read on entry to read()).
  std::uint64_t inexact = 0, early = 0, bad_elapsed = 0, missed = 0;
  for (std::uint64_t c = 0; c < n; ++c) {
    const auto& t = app.timing[c];
    ASSERT_EQ(t.cycle, c);
    if (t.scheduled_ns != t0 + static_cast<std::int64_t>(t.period) * T) ++inexact;
    if (app.app_start[c] < t.scheduled_ns) ++early;
    if (c > 0) {
      if (t.periods_elapsed != t.period - app.timing[c - 1].period) ++bad_elapsed;
      missed += t.period - app.timing[c - 1].period - 1;
    }
  }
  EXPECT_EQ(app.timing[0].period, 0u);
  EXPECT_EQ(inexact, 0u);
  EXPECT_EQ(early, 0u);
  EXPECT_EQ(bad_elapsed, 0u);
  EXPECT_EQ(missed, rep.missed_periods);  // skipped periods are all accounted for

  // The measured mean period over the whole run, first to last actual start (our clock),
  // per schedule period: within 0.5 % of the setting.
  const auto& first = app.timing.front();
  const auto& last = app.timing.back();
  const double mean = static_cast<double>(app.app_start[n - 1] - app.app_start[0]) /
                      static_cast<double>(last.period - first.period);
  EXPECT_NEAR(mean, static_cast<double>(T), 0.005 * T)
      << "mean period " << mean << " ns; first start latency " << first.latency_ns << " ns, last "
      << last.latency_ns << " ns";
  // The same, robust against one late wake-up at either end: the median offset from the
  // schedule in the first and in the last 300 cycles.
  std::vector<std::int64_t> head, tail;
  for (std::uint64_t c = 0; c < 300; ++c) head.push_back(app.app_start[c] - app.timing[c].scheduled_ns);
  for (std::uint64_t c = n - 300; c < n; ++c) tail.push_back(app.app_start[c] - app.timing[c].scheduled_ns);
  const double drift_per_period = static_cast<double>(median_of(tail) - median_of(head)) /
                                  static_cast<double>(app.timing[n - 150].period - app.timing[150].period);
  EXPECT_LT(std::abs(drift_per_period), 0.005 * T);
  std::printf(
      "[ info ] mean period %.1f ns over %llu periods; median wake-up %lld ns, p99 %lld ns; %llu overruns\n",
      mean, static_cast<unsigned long long>(last.period - first.period),
      static_cast<long long>(rep.latency.median), static_cast<long long>(rep.latency.p99),
      static_cast<unsigned long long>(rep.overruns));
}

// A 10 ms loop whose cycle 5 takes 35 ms: periods 6, 7 and 8 start while it runs.
constexpr std::int64_t kSlowPeriod = 10 * kMs;
constexpr std::uint64_t kSlow = 5;

RunnerReport run_with_slow_cycle(OverrunPolicy policy, TestApp& app, std::uint64_t cycles) {
  app.slow_cycle = kSlow;
  app.slow_ns = 35 * kMs;
  RunnerSettings s = settings(kSlowPeriod, cycles);
  s.overrun = policy;
  PeriodicRunner<TestApp> runner(app, s);
  return runner.run();
}

std::uint64_t flagged_overruns(const TestApp& app, std::uint64_t cycles) {
  std::uint64_t n = 0;
  for (std::uint64_t c = 0; c < cycles; ++c) n += app.timing[c].overrun ? 1 : 0;
  return n;
}

// prepare() / start_at(): the set-up's time falls before t0, period 0 is scheduled at t0
// exactly (a bus continues its schedule from the last command before the loop), and a
// prepared runner that never starts ends cleanly.
TEST(PeriodicRunner, StartAtSchedulesPeriodZeroAtTheGivenTime) {
  constexpr std::int64_t T = 2 * kMs;
  {
    TestApp app(5);
    PeriodicRunner<TestApp> runner(app, settings(T, 5));
    runner.prepare();
    EXPECT_EQ(runner.cycles(), 0u);  // the threads wait
    const std::int64_t t0 = monotonic_ns() + 5 * kMs;
    runner.start_at(t0);
    runner.wait();
    EXPECT_EQ(runner.t0_ns(), t0);
    ASSERT_EQ(runner.cycles(), 5u);
    for (std::uint64_t c = 0; c < 5; ++c)
      EXPECT_EQ(app.timing[c].scheduled_ns, t0 + static_cast<std::int64_t>(app.timing[c].period) * T);
    EXPECT_EQ(app.timing[0].period, 0u);
    EXPECT_GE(app.app_start[0], t0);
    EXPECT_THROW(runner.start_at(t0), std::logic_error);
  }
  {
    TestApp app(3);
    PeriodicRunner<TestApp> runner(app, settings(T, 3));
    runner.prepare();
    const std::int64_t t0 = monotonic_ns() - kMs;  // already past: period 0 at once
    runner.start_at(t0);
    runner.wait();
    EXPECT_EQ(app.timing[0].scheduled_ns, t0);
  }
  {
    TestApp app(3);
    PeriodicRunner<TestApp> runner(app, settings(T, 3));
    runner.prepare();
  }  // destroyed without start_at(): no cycle, no hang
}

TEST(PeriodicRunner, OverrunIsCountedAndSkipPolicyWaitsForTheNextPeriod) {
  constexpr std::uint64_t n = 20;
  TestApp app(n);
  const RunnerReport rep = run_with_slow_cycle(OverrunPolicy::skip, app, n);
  ASSERT_EQ(rep.cycles, n);
  const auto& slow = app.timing[kSlow];
  const auto& next = app.timing[kSlow + 1];
  EXPECT_TRUE(slow.overrun);
  EXPECT_GE(slow.compute_ns, 35 * kMs);
  EXPECT_GE(rep.overruns, 1u);
  EXPECT_EQ(rep.overruns, flagged_overruns(app, n));  // every overrun counted, none hidden
  // The next cycle runs in the first period that starts after the slow one ended...
  const std::int64_t slow_end = app.app_end[kSlow];
  EXPECT_GT(next.scheduled_ns, slow_end);
  EXPECT_LE(next.scheduled_ns - kSlowPeriod, next.start_ns);  // ...and not later than that
  EXPECT_GE(next.period, kSlow + 4);                          // 6, 7, 8 were skipped
  EXPECT_GE(app.app_start[kSlow + 1], next.scheduled_ns);     // it waited for its start
  EXPECT_EQ(next.periods_elapsed, next.period - kSlow);
  // ... and the missed periods are counted.
  std::uint64_t missed = 0;
  for (std::uint64_t c = 1; c < n; ++c) missed += app.timing[c].periods_elapsed - 1;
  EXPECT_EQ(rep.missed_periods, missed);
  EXPECT_GE(rep.missed_periods, 3u);
  // The schedule stayed absolute.
  for (std::uint64_t c = 0; c < n; ++c)
    EXPECT_EQ(app.timing[c].scheduled_ns,
              rep.t0_ns + static_cast<std::int64_t>(app.timing[c].period) * kSlowPeriod);
}

TEST(PeriodicRunner, OverrunWithImmediatePolicyCatchesUpWithoutSkipping) {
  constexpr std::uint64_t n = 20;
  TestApp app(n);
  const RunnerReport rep = run_with_slow_cycle(OverrunPolicy::immediate, app, n);
  ASSERT_EQ(rep.cycles, n);
  EXPECT_EQ(rep.missed_periods, 0u);
  for (std::uint64_t c = 0; c < n; ++c) {
    EXPECT_EQ(app.timing[c].period, c) << "immediate never skips a period";
    EXPECT_EQ(app.timing[c].periods_elapsed, 1u);
  }
  // The slow cycle ends at about t0 + 85 ms (period 8.5): cycles 6, 7 and 8 run at once,
  // back to back, before period 9 starts; the ones that end after their period are overruns.
  const std::int64_t p9 = app.timing[9].scheduled_ns;
  for (std::uint64_t c = kSlow + 1; c <= kSlow + 3; ++c) {
    EXPECT_LT(app.app_start[c], p9) << "cycle " << c << " waited instead of running at once";
    EXPECT_GE(app.app_start[c], app.app_end[c - 1]);
  }
  EXPECT_GE(app.app_start[9], p9);  // back on schedule
  EXPECT_TRUE(app.timing[kSlow].overrun);
  EXPECT_TRUE(app.timing[kSlow + 1].overrun);  // ended after period 7 began
  EXPECT_TRUE(app.timing[kSlow + 2].overrun);  // ended after period 8 began
  EXPECT_GE(rep.overruns, 3u);
  EXPECT_EQ(rep.overruns, flagged_overruns(app, n));
  EXPECT_GE(app.timing[kSlow + 1].latency_ns, 24 * kMs);  // late by the overrun, and says so
}

TEST(PeriodicRunner, DefaultOverrunPolicyIsSkip) {
  EXPECT_EQ(RunnerSettings{}.overrun, OverrunPolicy::skip);
  EXPECT_STREQ(to_string(OverrunPolicy::skip), "skip");
  EXPECT_STREQ(to_string(OverrunPolicy::immediate), "immediate");
}

TEST(PeriodicRunner, StopsOnRequestAndReportsTiming) {
  TestApp app(100000);
  RunnerSettings s = settings(kMs, 0);  // no limit
  PeriodicRunner<TestApp> runner(app, s);
  runner.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_GT(runner.latency().count(), 0u);  // the statistics are live, readable meanwhile
  runner.request_stop();
  runner.wait();
  const RunnerReport rep = runner.report();
  EXPECT_GT(rep.cycles, 20u);
  EXPECT_LT(rep.cycles, 100000u);
  EXPECT_EQ(rep.latency.count, rep.cycles);
  EXPECT_EQ(rep.compute.count, rep.cycles);
  EXPECT_LE(rep.latency.min, rep.latency.median);
  EXPECT_LE(rep.latency.median, rep.latency.p99);
  EXPECT_LE(rep.latency.p99, rep.latency.p999);
  EXPECT_LE(rep.latency.p999, rep.latency.max);
  EXPECT_EQ(rep.ring_pushed + rep.ring_dropped, rep.cycles);
  EXPECT_TRUE(runner.finished());
}

TEST(PeriodicRunner, ReadFailureStopsTheDrivesAndLatches) {
  constexpr std::uint64_t n = 40;
  TestApp app(n);
  app.fail_read_at = 10;
  PeriodicRunner<TestApp> runner(app, settings(kMs, n));
  const RunnerReport rep = runner.run();
  EXPECT_EQ(rep.faults, static_cast<std::uint32_t>(kFaultReadFailed));
  EXPECT_EQ(rep.first_fault.fault, static_cast<std::uint32_t>(kFaultReadFailed));
  EXPECT_EQ(rep.first_fault.cycle, 10u);
  EXPECT_FALSE(rep.first_fault.by_monitor);
  EXPECT_EQ(app.computed.load(), 10u);  // no control after the fault
  EXPECT_EQ(app.compute_after_fault.load(), 0u);
  EXPECT_EQ(app.nonzero_after_fault.load(), 0u);
  EXPECT_EQ(app.drive.load(), 0.0);
  EXPECT_GE(app.zero_calls.load(), 1u);
  for (std::uint64_t c = 10; c < n; ++c) EXPECT_NE(app.timing[c].faults, 0u);
  EXPECT_EQ(runner_faults_text(rep.faults), "read failed");
}

TEST(PeriodicRunner, ReportsWhatTheSetUpGot) {
  TestApp app(50);
  RunnerSettings s = settings(kMs, 50);
  s.rt.priority = 70;
  s.rt.cpu = kLastCpu;
  PeriodicRunner<TestApp> runner(app, s);
  const RunnerReport rep = runner.run();
  const RealtimeGrant& g = rep.grant;
  EXPECT_TRUE(g.scheduler.requested);
  EXPECT_TRUE(g.affinity.requested);
  EXPECT_TRUE(g.memory_lock.requested);
  EXPECT_TRUE(g.stack_prefault.granted);  // always possible
  EXPECT_TRUE(g.heap_prefault.granted);
  EXPECT_EQ(g.scheduler.detail, "70");
  if (!g.scheduler.granted) {
    EXPECT_FALSE(g.scheduler.error.empty());
  }
  EXPECT_NE(g.summary().find("SCHED_FIFO 70"), std::string::npos);
  EXPECT_EQ(g.complete(), g.denied().empty());
  std::printf("[ info ] %s\n", g.summary().c_str());

  RunnerSettings off = settings(kMs, 10);
  off.rt.enabled = false;
  TestApp app2(10);
  PeriodicRunner<TestApp> plain(app2, off);
  const RunnerReport rep2 = plain.run();
  EXPECT_EQ(rep2.cycles, 10u);
  EXPECT_FALSE(rep2.grant.scheduler.requested);
  EXPECT_FALSE(rep2.grant.memory_lock.requested);
  EXPECT_TRUE(rep2.grant.complete());
}

TEST(PeriodicRunner, WithoutTheRightsItRunsAnywayAndSaysSoOnce) {
  // A child process drops to an unprivileged user (uid/gid 65534) when it is root, runs 300
  // cycles with the default real-time settings and stderr in a file, and reports through its
  // exit status. As a normal user the test runs the same without the drop.
  char path[] = "/tmp/tasc-rt-stderr-XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  const bool root = geteuid() == 0;
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    dup2(fd, 2);
    if (root && (setgroups(0, nullptr) != 0 || setresgid(65534, 65534, 65534) != 0 ||
                 setresuid(65534, 65534, 65534) != 0))
      _exit(10);
    if (geteuid() == 0) _exit(11);
    TestApp app(300);
    RunnerSettings s = settings(kMs, 300);
    s.rt.warn = true;
    PeriodicRunner<TestApp> runner(app, s);
    const RunnerReport rep = runner.run();
    if (rep.cycles != 300) _exit(12);
    if (rep.grant.is_root) _exit(13);
    // Without CAP_SYS_NICE (and with RLIMIT_RTPRIO 0, the default) SCHED_FIFO is refused;
    // without CAP_IPC_LOCK and an unlimited RLIMIT_MEMLOCK the memory lock is not tried.
    if (!rep.grant.scheduler.requested || rep.grant.scheduler.granted) _exit(14);
    if (rep.grant.denied().empty()) _exit(15);
    std::fflush(stderr);
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  std::string err;
  char buf[4096];
  lseek(fd, 0, SEEK_SET);
  for (ssize_t k; (k = read(fd, buf, sizeof buf)) > 0;) err.append(buf, static_cast<size_t>(k));
  close(fd);
  unlink(path);
  ASSERT_TRUE(WIFEXITED(status)) << err;
  ASSERT_EQ(WEXITSTATUS(status), 0) << "child check " << WEXITSTATUS(status) << "; stderr:\n" << err;
  // Exactly one line, naming what was refused.
  std::size_t lines = 0;
  for (std::size_t p = 0; (p = err.find("tasc realtime:", p)) != std::string::npos; ++p) ++lines;
  EXPECT_EQ(lines, 1u) << err;
  EXPECT_NE(err.find("SCHED_FIFO 80: NOT granted"), std::string::npos) << err;
  std::printf("[ info ] unprivileged: %s", err.c_str());
}

}  // namespace
