// The loop reads its measurements through the one simulated world, with the world's sensor
// timing: a camera at 30 Hz and 40 ms latency is not seen before its first frame arrives,
// then holds each frame for a frame period.
#include <gtest/gtest.h>

#include <tasc/loop/simulation.hpp>

#include <stdexcept>
#include <string>

namespace {

using tasc::loop::RunResult;
using tasc::loop::RunSettings;

/// True if a frame (captured at k / 30 s) is delivered at the cycle of time t (1 kHz): the
/// first cycle with k / 30 <= t - 40 ms.
bool frame_arrives(double t) {
  for (int k = 0; k < 30; ++k) {
    const double due = k / 30.0 + 0.040;
    if (due <= t + 1e-9 && due > t - 1e-3 + 1e-9) return true;
  }
  return false;
}

TEST(LoopSensorTiming, TheCameraArrivesOneLatencyLateAndHoldsEachFrame) {
  RunSettings s;
  s.seconds = 0.6;
  s.log_rate = 1000;  // every cycle in the time series
  s.sensor_timing.push_back({{"b"}, 30.0, 0.040});
  const RunResult r = tasc::loop::run_simulation(s);
  ASSERT_EQ(r.rows(), 601u);
  int arrivals = 0, changes = 0;
  for (size_t row = 0; row < r.rows(); ++row) {
    const double t = r.at(row, "t");
    if (t < 0.040 - 1e-9) {
      EXPECT_EQ(r.at(row, "b.u.valid"), 0.0) << "no frame has arrived at t " << t;
      EXPECT_EQ(r.at(row, "b.u"), 0.0) << t;
      continue;
    }
    const bool changed =
        r.at(row, "b.u") != r.at(row - 1, "b.u") || r.at(row, "b.u.valid") != r.at(row - 1, "b.u.valid");
    if (frame_arrives(t) && changed) ++arrivals;  // a frame that arrived and was seen
    if (changed) ++changes;
    EXPECT_TRUE(!changed || frame_arrives(t)) << "the camera's reading changed between frames at t " << t;
  }
  // Every change is at a frame's arrival (checked above); the robot moves, so the frames
  // differ once the point is in view: at least 5 of the 17 frames that arrive by 0.6 s
  // (frame 16 at 573 ms) show a new value.
  EXPECT_EQ(arrivals, changes);
  EXPECT_GE(changes, 5);
  EXPECT_LE(changes, 17);
}

TEST(LoopSensorTiming, NamesThatMatchNoMeasurementOrOverlapAreTheWorldsErrors) {
  // validate() (test_closed_loop.cpp) does not know the task; the world names what is wrong
  // with the names.
  const auto run = [](std::vector<tasc::sim::SensorTiming> t) -> std::string {
    RunSettings s;
    s.seconds = 0.01;
    s.sensor_timing = std::move(t);
    try {
      tasc::loop::run_simulation(s);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "ran";
  };
  EXPECT_EQ(run({{{"zz"}, 30, 0.04}}), "run: sensor timing names 'zz', which matches no measurement");
  EXPECT_EQ(run({{{"b"}, 30, 0.04}, {{"b.u"}, 10, 0}}), "run: sensor timing names measurement 'b.u' twice");
  EXPECT_EQ(run({{{"b", "c"}, 30, 0.04}}), "ran");
}

}  // namespace
