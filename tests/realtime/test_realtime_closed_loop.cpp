// The RoSta closed loop through the periodic runner (RunSettings::realtime, what `tasc run`
// does by default): it converges like the fast run, runs on the real-time schedule, logs its
// time series through the ring on the logging thread, and reports the timing statistics and
// the ring's drops when the logging thread cannot keep up.
#include <gtest/gtest.h>
#include <tasc/loop/simulation.hpp>

#include <cmath>
#include <string>

namespace {

using tasc::loop::RunResult;
using tasc::loop::RunSettings;

RunSettings base(double seconds) {
  RunSettings s;
  s.seconds = seconds;
  s.rt.warn = false;
  return s;
}

TEST(RealtimeClosedLoop, ConvergesOnTheRealTimeScheduleAndLogsThroughTheRing) {
  RunSettings fast_s = base(4);
  const RunResult fast = tasc::loop::run_simulation(fast_s);
  RunSettings rt_s = base(4);
  rt_s.realtime = true;
  const RunResult rt = tasc::loop::run_simulation(rt_s);

  EXPECT_FALSE(fast.realtime.enabled);
  ASSERT_TRUE(rt.realtime.enabled);
  const auto& p = rt.realtime.report;
  // 4 s at 1 kHz: periods 0..4000; every period has its cycle or is counted as missed.
  EXPECT_EQ(p.period_ns, 1'000'000);
  EXPECT_EQ(p.periods, 4001u);
  EXPECT_EQ(p.cycles + p.missed_periods, p.periods);
  EXPECT_EQ(static_cast<std::uint64_t>(rt.cycles), p.cycles);
  EXPECT_EQ(p.latency.count, p.cycles);
  EXPECT_EQ(p.compute.count, p.cycles);
  EXPECT_GT(p.compute.median, 0);
  EXPECT_EQ(p.faults, 0u);
  EXPECT_FALSE(rt.realtime.latency_bins.empty());
  // The time series came through the ring, decimated as in the fast run (100 rows/s plus
  // the last): one row per 10 ms slot that had a cycle.
  EXPECT_EQ(p.ring_pushed + p.ring_dropped, p.cycles);
  EXPECT_EQ(rt.realtime.rows_from_ring, rt.rows());
  EXPECT_EQ(fast.rows(), 401u);
  EXPECT_GE(rt.rows(), 390u);
  EXPECT_LE(rt.rows(), 401u);
  if (p.ring_dropped == 0 && p.missed_periods == 0) {
    EXPECT_EQ(rt.rows(), fast.rows());
  }
  double last_t = -1;
  for (size_t row = 0; row < rt.rows(); ++row) {
    const double t = rt.at(row, "t");
    EXPECT_GT(t, last_t);
    last_t = t;
  }
  EXPECT_NEAR(last_t, 4.0, 0.05);  // the last period, or the last one that had a cycle
  // The same convergence as the fast run (the study's outputs within tolerance).
  EXPECT_TRUE(fast.converged);
  EXPECT_TRUE(rt.converged);
  ASSERT_EQ(rt.outputs.size(), fast.outputs.size());
  for (size_t i = 0; i < rt.outputs.size(); ++i) {
    EXPECT_TRUE(rt.outputs[i].converged) << rt.outputs[i].name;
    EXPECT_NEAR(rt.outputs[i].final, fast.outputs[i].final, rt.outputs[i].tolerance) << rt.outputs[i].name;
  }
  const std::string text = tasc::loop::timing_text(rt);
  EXPECT_NE(text.find("wake-up latency"), std::string::npos) << text;
  EXPECT_NE(text.find("compute time"), std::string::npos);
  EXPECT_NE(text.find("overrun policy skip"), std::string::npos);
  EXPECT_NE(tasc::loop::timing_text(fast).find("--fast"), std::string::npos);
  const std::string json = tasc::loop::summary_json(rt);
  EXPECT_NE(json.find("\"mode\": \"realtime\""), std::string::npos);
  EXPECT_NE(json.find("\"p999\": "), std::string::npos);
  EXPECT_NE(tasc::loop::summary_json(fast).find("\"realtime\": null"), std::string::npos);
}

TEST(RealtimeClosedLoop, RingDropsAreCountedWhenTheLoggerCannotKeepUp) {
  // 5 kHz into a ring of 2 records, drained every 2 ms: most records cannot be handed over.
  RunSettings s = base(1);
  s.realtime = true;
  s.rate = 5000;
  s.ring_capacity = 2;
  const RunResult r = tasc::loop::run_simulation(s);
  const auto& p = r.realtime.report;
  EXPECT_EQ(p.ring_capacity, 2u);
  EXPECT_GT(p.ring_dropped, 0u);
  EXPECT_EQ(p.ring_pushed + p.ring_dropped, p.cycles);  // every record either handed over or counted
  EXPECT_LE(r.realtime.rows_from_ring, p.ring_pushed);
  EXPECT_EQ(r.faults, 0u);  // the cycle itself did not care
  EXPECT_NE(tasc::loop::timing_text(r).find(std::to_string(p.ring_dropped) + " dropped"), std::string::npos);
}

TEST(RealtimeClosedLoop, ImmediatePolicyRunsEveryPeriod) {
  RunSettings s = base(0.5);
  s.realtime = true;
  s.overrun = tasc::realtime::OverrunPolicy::immediate;
  const RunResult r = tasc::loop::run_simulation(s);
  EXPECT_EQ(r.realtime.report.policy, tasc::realtime::OverrunPolicy::immediate);
  EXPECT_EQ(r.realtime.report.missed_periods, 0u);
  EXPECT_EQ(r.realtime.report.cycles, 501u);
}

TEST(RealtimeClosedLoop, BadWatchdogDeadlineIsAClearError) {
  RunSettings s = base(1);
  s.realtime = true;
  s.watchdog_deadline = -1;
  EXPECT_THROW(tasc::loop::run_simulation(s), std::invalid_argument);
}

}  // namespace
