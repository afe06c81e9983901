// Each measurement's health over a run's loop cycles (RunResult::measurements): the counter
// the cycle feeds (intervals, ages, stale cycles, no allocation), and the closed loop through
// the simulated world behind the hardware: blackouts are the invalid intervals, the camera's
// frame rate and latency are the ages, a camera too late for the kernel is stale; the summary's
// text and JSON say so.
#include <gtest/gtest.h>
#include <tasc/json.hpp>
#include <tasc/loop/health.hpp>
#include <tasc/loop/simulation.hpp>
#include <tasc/realtime/allocation_counter.hpp>

#include <cmath>
#include <memory>
#include <string>

namespace {

using tasc::loop::MeasurementHealth;
using tasc::loop::MeasurementHealthCounter;
using tasc::loop::RunResult;
using tasc::loop::RunSettings;

const MeasurementHealth& health(const RunResult& r, const std::string& name) {
  for (const auto& m : r.measurements)
    if (m.name == name) return m;
  throw std::invalid_argument("no measurement " + name);
}

MeasurementHealth summary(const MeasurementHealthCounter& c) {
  MeasurementHealth h;
  c.summarize(h);
  return h;
}

TEST(MeasurementHealthCounter, IntervalsFromTheStartAfterValidAndStillAtTheEnd) {
  MeasurementHealthCounter c;
  // t 0..9: invalid 0-2, valid 3-4, invalid 5-6, valid 7-8, invalid 9 (to the end).
  const bool valid[] = {false, false, false, true, true, false, false, true, true, false};
  for (int k = 0; k < 10; ++k) c.record(k * 0.5, valid[k], 0.01);
  const MeasurementHealth h = summary(c);
  EXPECT_EQ(h.valid_cycles, 4u);
  EXPECT_EQ(h.invalid_cycles, 6u);
  EXPECT_DOUBLE_EQ(h.valid_percent(), 40.0);
  ASSERT_EQ(h.invalid.size(), 3u);
  EXPECT_DOUBLE_EQ(h.invalid[0].from, 0.0);
  EXPECT_DOUBLE_EQ(h.invalid[0].to, 1.5) << "until the first valid cycle";
  EXPECT_DOUBLE_EQ(h.invalid[1].from, 2.5);
  EXPECT_DOUBLE_EQ(h.invalid[1].to, 3.5);
  EXPECT_DOUBLE_EQ(h.invalid[2].from, 4.5);
  EXPECT_LT(h.invalid[2].to, 0) << "still invalid at the end";
  EXPECT_EQ(h.more_intervals, 0u);
}

TEST(MeasurementHealthCounter, KeepsTheFirstSixteenIntervalsAndCountsTheRest) {
  MeasurementHealthCounter c;
  for (int k = 0; k < 25; ++k) {  // 25 intervals: invalid at 10 k, valid at 10 k + 1
    c.record(10.0 * k, false, 0);
    c.record(10.0 * k + 1, true, 0);
  }
  const MeasurementHealth h = summary(c);
  ASSERT_EQ(h.invalid.size(), 16u);
  EXPECT_EQ(h.more_intervals, 9u);
  EXPECT_DOUBLE_EQ(h.invalid[15].from, 150.0);
  EXPECT_DOUBLE_EQ(h.invalid[15].to, 151.0);
  EXPECT_EQ(h.invalid_cycles, 25u);
  // A counted interval that ends does not change a kept one.
  c.record(300, false, 0);
  c.record(301, true, 0);
  EXPECT_DOUBLE_EQ(summary(c).invalid[15].to, 151.0);
  EXPECT_EQ(summary(c).more_intervals, 10u);
}

TEST(MeasurementHealthCounter, MaxAndMedianAgeOfTheValidReadingsAndStaleCycles) {
  MeasurementHealthCounter c;
  // A camera held between frames: ages 40, 41, ..., 72 ms, three times over; invalid readings'
  // ages do not count.
  for (int rep = 0; rep < 3; ++rep)
    for (int ms = 40; ms <= 72; ++ms) c.record(0, true, ms * 1e-3);
  c.record(0, false, 5.0);
  c.stale();
  c.stale();
  const MeasurementHealth h = summary(c);
  EXPECT_DOUBLE_EQ(h.max_age, 0.072);
  EXPECT_NEAR(h.median_age, 0.056, 1e-12) << "the middle age, exact (each bin holds one age)";
  EXPECT_EQ(h.stale_cycles, 2u);
  // Spread ages: within the bin's 2.3 %.
  MeasurementHealthCounter spread;
  for (int k = 1; k <= 1001; ++k) spread.record(0, true, 1e-3 * (1.0 + k * 1e-4));
  EXPECT_NEAR(summary(spread).median_age, 1e-3 * 1.0501, 0.023 * 1.05e-3);
  // Age 0 (a reading captured now, chi_q) is its own bin; no reading: 0.
  MeasurementHealthCounter zero;
  for (int k = 0; k < 5; ++k) zero.record(0, true, 0);
  zero.record(0, true, 1.0);
  EXPECT_EQ(summary(zero).median_age, 0.0);
  EXPECT_EQ(summary(zero).max_age, 1.0);
  EXPECT_EQ(summary(MeasurementHealthCounter{}).median_age, 0.0);
  // Far outside the histogram's range: the first and the last bin, the max exact.
  EXPECT_EQ(MeasurementHealthCounter::bin(1e-12), 1);
  EXPECT_EQ(MeasurementHealthCounter::bin(1e300), MeasurementHealthCounter::kBins - 1);
}

TEST(MeasurementHealthCounter, RecordingDoesNotAllocate) {
  auto c = std::make_unique<MeasurementHealthCounter>();
  tasc::realtime::AllocationCounts n;
  {
    tasc::realtime::AllocationGuard guard;
    for (int k = 0; k < 100'000; ++k) {
      c->record(k * 1e-3, k % 7 != 0, (k % 50) * 1e-3);  // 14 286 intervals, most of them not kept
      if (k % 3 == 0) c->stale();
    }
    n = guard.counts();
  }
  EXPECT_EQ(n.allocations, 0) << n.bytes << " bytes";
  EXPECT_EQ(n.deallocations, 0);
  EXPECT_EQ(summary(*c).more_intervals, 14'286u - 16u);
}

// ----- the closed loop ------------------------------------------------------------------------

TEST(LoopMeasurementHealth, ABlackoutIsTheInvalidIntervalOfItsMeasurement) {
  RunSettings s;
  s.seconds = 6;
  s.blackouts.push_back({{"d"}, 2.0, 3.0});
  s.blackouts.push_back({{"a.force_z"}, 5.5, 100.0});  // until after the end
  const RunResult r = tasc::loop::run_simulation(s);
  ASSERT_EQ(r.measurements.size(), 11u);
  EXPECT_EQ(r.measurements[0].name, "a.force_z") << "in task order";
  const auto& d = health(r, "d.range");
  EXPECT_EQ(d.source, "world.d.range") << "the built-in sim backend binds every measurement to the world";
  EXPECT_EQ(d.valid_cycles + d.invalid_cycles, static_cast<std::uint64_t>(r.cycles)) << "loop cycles only";
  EXPECT_EQ(d.invalid_cycles, 1000u) << "[2, 3) s at 1 kHz";
  ASSERT_EQ(d.invalid.size(), 1u);
  EXPECT_NEAR(d.invalid[0].from, 2.0, 1e-9);
  EXPECT_NEAR(d.invalid[0].to, 3.0, 1e-9);
  EXPECT_EQ(d.stale_cycles, 0u);
  EXPECT_EQ(d.max_age, 0.0) << "the world's laser has no latency";
  const auto& f = health(r, "a.force_z");
  ASSERT_EQ(f.invalid.size(), 1u);
  EXPECT_NEAR(f.invalid[0].from, 5.5, 1e-9);
  EXPECT_LT(f.invalid[0].to, 0) << "still invalid at the end";
  EXPECT_EQ(health(r, "c.u").invalid_cycles, 0u);
  // The text: one line per measurement that was invalid at times, and one for all.
  const std::string text = tasc::loop::summary_text(r);
  EXPECT_NE(text.find("measurement d.range (world.d.range): invalid 2.000-3.000 s; valid 83.3 % of cycles, "
                      "max age 0.000 s\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("measurement a.force_z (world.a.force_z): invalid 5.500-end; valid 91.7 % of cycles"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("measurement c.u "), std::string::npos) << "always valid: no line";
  EXPECT_NE(text.find("measurements: 11 bound (a.force_z <- world.a.force_z, a.torque_x <- "),
            std::string::npos)
      << text;
  EXPECT_NE(text.find(", 4 invalid at times (a.force_z, b.u, b.v, d.range)\n"), std::string::npos) << text;
  // The JSON: every measurement, the intervals as [from, to] ([from, null] at the end).
  const auto j = tasc::json::Json::parse(tasc::loop::summary_json(r));
  const auto& m = j.at("measurements");
  ASSERT_EQ(m.size(), 11u);
  EXPECT_EQ(m[7].at("name"), "d.range");
  EXPECT_EQ(m[7].at("source"), "world.d.range");
  EXPECT_EQ(m[7].at("invalid_cycles"), 1000);
  EXPECT_NEAR(m[7].at("invalid")[0][0].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(m[7].at("invalid")[0][1].get<double>(), 3.0, 1e-9);
  EXPECT_TRUE(m[0].at("invalid")[0][1].is_null());
  EXPECT_EQ(m[7].at("more_intervals"), 0);
  EXPECT_EQ(m[7].at("stale_cycles"), 0);
  EXPECT_EQ(m[7].at("max_age_s"), 0.0);
}

TEST(LoopMeasurementHealth, ManyBlackoutsKeepSixteenIntervalsAndSayHowManyMore) {
  RunSettings s;
  s.seconds = 3;
  // 20 blackouts of 20 cycles: t 0.1 k + 0.051 ... + 0.070 (the edges between two cycles).
  for (int k = 0; k < 20; ++k) s.blackouts.push_back({{"d"}, 0.1 * k + 0.0505, 0.1 * k + 0.0705});
  const RunResult r = tasc::loop::run_simulation(s);
  const auto& d = health(r, "d.range");
  ASSERT_EQ(d.invalid.size(), 16u);
  EXPECT_EQ(d.more_intervals, 4u);
  EXPECT_EQ(d.invalid_cycles, 20u * 20u);
  EXPECT_NEAR(d.invalid[15].from, 1.551, 1e-9);
  EXPECT_NEAR(d.invalid[15].to, 1.571, 1e-9);
  const std::string text = tasc::loop::summary_text(r);
  EXPECT_NE(text.find("measurement d.range (world.d.range): invalid 0.051-0.071 s, 0.151-0.171 s, "),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("1.551-1.571 s, ... and 4 more; valid 86.7 % of cycles"), std::string::npos) << text;
}

TEST(LoopMeasurementHealth, TheCamerasFrameRateAndLatencyAreItsAges) {
  RunSettings s;
  s.seconds = 2;
  s.sensor_timing.push_back({{"b"}, 30.0, 0.040});  // 30 Hz, 40 ms late
  const RunResult r = tasc::loop::run_simulation(s);
  const auto& b = health(r, "b.u");
  // A frame captured at k / 30 s arrives 40 ms later and is held until the next: ages from
  // 40 ms to 40 ms + one frame period (less one 1 ms cycle).
  EXPECT_GT(b.max_age, 0.0725);
  EXPECT_LT(b.max_age, 0.0735);
  EXPECT_GT(b.median_age, 0.050);
  EXPECT_LT(b.median_age, 0.063);
  EXPECT_GT(b.invalid_cycles, 40u) << "nothing before the first frame arrives";
  // 40 to 73 ms is within the kernel's 0.2 s, but its model history starts with the first aged
  // reading: until it reaches back that far (docs/kernel.md), the readings are stale.
  EXPECT_GT(b.stale_cycles, 30u);
  EXPECT_LT(b.stale_cycles, 110u) << "stale only until the history reaches back one age";
  EXPECT_EQ(health(r, "c.u").max_age, 0.0) << "the other camera point has no timing";
  const std::string text = tasc::loop::summary_text(r);
  EXPECT_NE(text.find("max age 0.073 s\n"), std::string::npos) << text;
}

TEST(LoopMeasurementHealth, AReadingTooOldForTheKernelIsStaleAndTheCsvSaysSo) {
  RunSettings s;
  s.seconds = 1.5;
  s.log_rate = 1000;                                // every cycle a row
  s.sensor_timing.push_back({{"b"}, 30.0, 0.250});  // older than the kernel's 0.2 s
  const RunResult r = tasc::loop::run_simulation(s);
  const auto& b = health(r, "b.u");
  EXPECT_GT(b.valid_cycles, 1000u);
  EXPECT_EQ(b.stale_cycles, b.valid_cycles) << "every valid reading too old to use";
  EXPECT_EQ(health(r, "c.u").stale_cycles, 0u);
  ASSERT_EQ(r.columns.back(), "stale");
  std::size_t stale_rows = 0;
  for (std::size_t row = 0; row < r.rows(); ++row) {
    const double expect = r.at(row, "b.u.valid") != 0 ? 2.0 : 0.0;  // b.u and b.v
    EXPECT_EQ(r.at(row, "stale"), expect) << "t " << r.at(row, "t");
    if (expect > 0) ++stale_rows;
  }
  EXPECT_GT(stale_rows, 1000u);
  const std::string text = tasc::loop::summary_text(r);
  EXPECT_NE(text.find("measurement b.u (world.b.u): invalid 0.000-"), std::string::npos) << text;
  EXPECT_NE(text.find(" s; stale " + std::to_string(b.stale_cycles) + " cycles (too old to use); valid "),
            std::string::npos)
      << text;
  EXPECT_NE(text.find(", 2 stale at times (b.u, b.v)"), std::string::npos) << text;
}

}  // namespace
