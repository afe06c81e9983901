// The loop reads its measurements through the one simulated world, with the world's sensor
// timing: a camera at 30 Hz and 40 ms latency is not seen before its first frame arrives,
// then holds each frame for a frame period.
#include <gtest/gtest.h>

#include <tasc/loop/simulation.hpp>

namespace {

using tasc::loop::RunResult;
using tasc::loop::RunSettings;

TEST(LoopSensorTiming, TheCameraArrivesOneLatencyLateAndHoldsEachFrame) {
  RunSettings s;
  s.seconds = 0.3;
  s.log_rate = 1000;  // every cycle in the time series
  s.sensor_timing.push_back({{"b"}, 30.0, 0.040});
  const RunResult r = tasc::loop::run_simulation(s);
  ASSERT_EQ(r.rows(), 301u);
  int changes = 0;
  for (size_t row = 0; row < r.rows(); ++row) {
    const double t = r.at(row, "t");
    if (t < 0.040 - 1e-9) {
      EXPECT_EQ(r.at(row, "b.u.valid"), 0.0) << "no frame has arrived at t " << t;
      EXPECT_EQ(r.at(row, "b.u"), 0.0) << t;
    } else {
      EXPECT_EQ(r.at(row, "b.u.valid"), 1.0) << t;
    }
    if (row > 0 && r.at(row, "b.u") != r.at(row - 1, "b.u")) ++changes;
  }
  // Frames 0..7 arrive at 40, 73, 107, 140, 173, 207, 240, 273 ms: the camera's reading
  // changes exactly there (the robot moves between the frames).
  EXPECT_EQ(changes, 8);
}

}  // namespace
