// The loop reads its measurements through the one simulated world, with the world's sensor
// timing: a camera at 30 Hz and 40 ms latency is not seen before its first frame arrives,
// then holds each frame for a frame period.
#include <gtest/gtest.h>

#include <tasc/loop/simulation.hpp>

#include <limits>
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

/// The message of validate(s, names), or "valid".
std::string invalid(const RunSettings& s, tasc::loop::SettingNames names = tasc::loop::SettingNames::fields) {
  try {
    tasc::loop::validate(s, names);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "valid";
}

TEST(LoopSensorTiming, TheTimingsAreValidatedByFieldOrByOption) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const auto with = [](std::vector<tasc::sim::SensorTiming> t,
                       tasc::loop::SettingNames names = tasc::loop::SettingNames::fields) {
    RunSettings s;
    s.sensor_timing = std::move(t);
    return invalid(s, names);
  };
  EXPECT_EQ(with({{{"b", "c"}, 30, 0.04}, {{"d.range"}, 1000, 0}}), "valid");
  EXPECT_EQ(with({{{"b", "c"}, nan, 0.04}}),
            "run: sensor_timing b,c: rate must be a finite number in (0, 100000] Hz, got nan");
  EXPECT_EQ(with({{{"b"}, 0, 0.04}}),
            "run: sensor_timing b: rate must be a finite number in (0, 100000] Hz, got 0");
  EXPECT_EQ(with({{{"b"}, -30, 0.04}}),
            "run: sensor_timing b: rate must be a finite number in (0, 100000] Hz, got -30");
  EXPECT_EQ(with({{{"b"}, 1e300, 0.04}}),
            "run: sensor_timing b: rate must be a finite number in (0, 100000] Hz, got 1e+300");
  EXPECT_EQ(with({{{"b"}, 2000, 0.04}}),
            "run: sensor_timing b: rate 2000 Hz is above rate 1000 Hz (a sensor is read once a cycle)");
  EXPECT_EQ(with({{{"b"}, 30, inf}}),
            "run: sensor_timing b: latency must be a finite number in [0, 1] s, got inf");
  EXPECT_EQ(with({{{"b"}, 30, -0.001}}),
            "run: sensor_timing b: latency must be a finite number in [0, 1] s, got -0.001");
  EXPECT_EQ(with({{{"b"}, 30, 1.5}}),
            "run: sensor_timing b: latency must be a finite number in [0, 1] s, got 1.5");
  EXPECT_EQ(with({{{}, 30, 0.04}}), "run: sensor_timing: names no measurement");
  EXPECT_EQ(with({{{"b", ""}, 30, 0.04}}), "run: sensor_timing: an empty measurement name");
  EXPECT_EQ(with({{{"b", "c"}, 30, 0.04}, {{"c"}, 10, 0}}),
            "run: sensor_timing c: 'c' is already timed by sensor_timing b,c (a measurement has one sensor "
            "timing)");
  // `tasc run` names its option and the parts of NAMES:RATE:LATENCY.
  EXPECT_EQ(with({{{"b"}, 2000, 0.04}}, tasc::loop::SettingNames::options),
            "run: --sensor-timing b: RATE 2000 Hz is above --rate 1000 Hz (a sensor is read once a cycle)");
  EXPECT_EQ(with({{{"b"}, 30, 2}}, tasc::loop::SettingNames::options),
            "run: --sensor-timing b: LATENCY must be a finite number in [0, 1] s, got 2");
}

TEST(LoopSensorTiming, NamesThatMatchNoMeasurementOrOverlapAreTheWorldsErrors) {
  // validate() does not know the task; the world names what is wrong with the names.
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
