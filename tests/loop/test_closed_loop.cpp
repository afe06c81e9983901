// The simulated RoSta closed loop (the seed's Fig. 4 and Fig. 5), end to end through
// tasc::loop::run_simulation: the same code path as `tasc run`.
#include <gtest/gtest.h>
#include <tasc/loop/simulation.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace {

using tasc::loop::RunResult;
using tasc::loop::RunSettings;

const tasc::loop::OutputSummary& output(const RunResult& r, const std::string& name) {
  for (const auto& o : r.outputs)
    if (o.name == name) return o;
  throw std::invalid_argument("no output " + name);
}

// Tolerances this test holds the outputs to (they are also the task file's).
const std::map<std::string, double> kTolerance = {
    {"a.force_z", 0.2}, {"a.torque_x", 0.01}, {"a.torque_y", 0.01}, {"b.u", 0.001},
    {"b.v", 0.001},     {"c.u", 0.001},       {"c.v", 0.001},       {"d.range", 0.0005},
};
constexpr double kCartPositionTolerance = 0.05;  // m: "close to its desired position" (Fig. 5)
constexpr double kCartHeadingTolerance = 0.05;   // rad

TEST(ClosedLoop, RostaConvergesFromAwayWithDisturbances) {
  RunSettings s;  // defaults: RoSta, 1 kHz, disturbance 5 mm / 5 mrad on all 30 chi_u, start offset
  s.seconds = 12;
  const RunResult r = tasc::loop::run_simulation(s);
  ASSERT_EQ(r.outputs.size(), 11u);
  EXPECT_EQ(r.faults, 0u);
  for (const auto& [name, tol] : kTolerance) {
    const auto& o = output(r, name);
    EXPECT_LE(std::abs(o.error), tol) << name << " final " << o.final << " reference " << o.reference;
    EXPECT_GE(o.time_to_converge, 0) << name;
    EXPECT_LT(o.time_to_converge, 6.0) << name << " converged only at " << o.time_to_converge << " s";
  }
  EXPECT_LE(std::abs(output(r, "cart.x_r").error), kCartPositionTolerance);
  EXPECT_LE(std::abs(output(r, "cart.y_r").error), kCartPositionTolerance);
  EXPECT_LE(std::abs(output(r, "cart.psi_r").error), kCartHeadingTolerance);
  EXPECT_TRUE(r.converged);
  // The start was well away from the goal: every output had something to do.
  ASSERT_GT(r.rows(), 10u);
  EXPECT_GT(std::abs(r.at(0, "a.torque_x") - output(r, "a.torque_x").reference), 0.5);
  EXPECT_GT(std::abs(r.at(0, "cart.x_r") - output(r, "cart.x_r").reference), 0.1);
  // The loop closure held along the way: the kernel's chi_f_hat (Newton, tolerance 1e-10) and
  // the simulated world's directly computed chi_f.
  EXPECT_LE(r.max_loop_residual, 1e-9);
  EXPECT_LE(r.max_true_loop_residual, 1e-12);
}

TEST(ClosedLoop, SecondTaskConvergesToo) {
  RunSettings s;
  s.task = "tripod_laser";
  s.seconds = 8;
  const RunResult r = tasc::loop::run_simulation(s);
  EXPECT_EQ(r.faults, 0u);
  for (const auto& o : r.outputs) EXPECT_TRUE(o.converged) << o.name << " error " << o.error;
  EXPECT_TRUE(r.converged);
}

RunSettings displaced_workpiece() {
  RunSettings s;
  s.seconds = 8;
  s.disturbance = 0;  // only the workpiece is displaced
  s.uncertainty = {{"workpiece.yaw", 0.03}, {"workpiece.pitch", -0.02}, {"workpiece.roll", 0.02},
                   {"workpiece.x", 0.02},   {"workpiece.y", -0.015},    {"workpiece.z", 0.01}};
  return s;
}

TEST(ClosedLoop, EstimatorFindsTheWorkpieceAndConvergesFaster) {
  RunSettings with = displaced_workpiece();
  with.estimate = {"workpiece"};
  RunSettings without = displaced_workpiece();
  without.estimate = {"none"};
  const RunResult a = tasc::loop::run_simulation(with);
  const RunResult b = tasc::loop::run_simulation(without);
  ASSERT_TRUE(a.converged);
  ASSERT_TRUE(b.converged);
  // chi_uI converges to the true value; `tasc task observability rosta` finds all six
  // directions observable from the task's measurements.
  ASSERT_EQ(a.estimated.size(), 6u);
  for (size_t i = 0; i < a.estimated.size(); ++i)
    EXPECT_NEAR(a.estimate_final[i], a.estimate_true[i], 1e-4) << a.estimated[i];
  EXPECT_TRUE(b.estimated.empty());
  // Faster: the worst and the summed time to converge of the task outputs.
  double worst_a = 0, worst_b = 0, sum_a = 0, sum_b = 0;
  for (const auto& [name, tol] : kTolerance) {
    worst_a = std::max(worst_a, output(a, name).time_to_converge);
    worst_b = std::max(worst_b, output(b, name).time_to_converge);
    sum_a += output(a, name).time_to_converge;
    sum_b += output(b, name).time_to_converge;
  }
  std::printf(
      "time to converge with estimator: worst %.3f s, sum %.3f s; without: worst %.3f s, sum %.3f s\n",
      worst_a, sum_a, worst_b, sum_b);
  EXPECT_LT(worst_a, worst_b - 0.1);
  EXPECT_LT(sum_a, sum_b - 0.5);
  // The force loop, where the workpiece's tilt matters most, converges at least 30% sooner.
  EXPECT_LT(output(a, "a.force_z").time_to_converge, 0.7 * output(b, "a.force_z").time_to_converge);
}

TEST(ClosedLoop, CameraOcclusionMidRun) {
  RunSettings s;
  s.seconds = 12;
  s.blackouts.push_back({{"b", "c"}, 1.0, 4.0});  // both holes lost from 1 s to 4 s
  const RunResult r = tasc::loop::run_simulation(s);
  EXPECT_EQ(r.faults, 0u) << "losing the camera is not a fault";
  size_t during = 0, after_visible = 0;
  for (size_t row = 0; row < r.rows(); ++row) {
    const double t = r.at(row, "t");
    if (t >= 1.0 && t < 4.0) {
      ++during;
      EXPECT_EQ(r.at(row, "b.u.valid"), 0.0) << t;
      EXPECT_EQ(r.at(row, "c.v.valid"), 0.0) << t;
      EXPECT_EQ(r.at(row, "a.force_z.valid"), 1.0) << "the other constraints keep working at " << t;
    } else if (t > 4.0 && r.at(row, "b.u.valid") == 1.0) {
      ++after_visible;
    }
  }
  EXPECT_GT(during, 250u);
  EXPECT_GT(after_visible, 500u) << "the holes are seen again after the occlusion";
  // While the camera is out the force loop still converges...
  size_t row_3s = 0;
  while (row_3s < r.rows() && r.at(row_3s, "t") < 3.9) ++row_3s;
  EXPECT_NEAR(r.at(row_3s, "a.force_z"), output(r, "a.force_z").reference, 0.2);
  // ...and everything recovers once the holes are back.
  for (const auto& [name, tol] : kTolerance) EXPECT_LE(std::abs(output(r, name).error), tol) << name;
  EXPECT_TRUE(r.converged);
}

TEST(ClosedLoop, BadSettingsAreClearErrors) {
  RunSettings s;
  s.task = "nosuchtask";
  EXPECT_THROW(tasc::loop::run_simulation(s), std::invalid_argument);
  s = RunSettings{};
  s.estimate = {"nosuchgroup"};
  try {
    tasc::loop::run_simulation(s);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nosuchgroup"), std::string::npos) << e.what();
  }
  s = RunSettings{};
  s.rate = 0;
  EXPECT_THROW(tasc::loop::run_simulation(s), std::invalid_argument);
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

TEST(ClosedLoop, EveryNumericSettingIsValidated) {
  const auto with = [](auto change) {
    RunSettings s;
    change(s);
    return invalid(s);
  };
  EXPECT_EQ(invalid(RunSettings{}), "valid");
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(with([](RunSettings& s) { s.seconds = 1e9; }),
            "run: seconds: must be a finite number in (0, 1e+06] s, got 1e+09");
  EXPECT_EQ(with([&](RunSettings& s) { s.seconds = inf; }),
            "run: seconds: must be a finite number in (0, 1e+06] s, got inf");
  EXPECT_EQ(with([&](RunSettings& s) { s.rate = inf; }),
            "run: rate: must be a finite number in [1, 100000] Hz, got inf");
  EXPECT_EQ(with([&](RunSettings& s) { s.log_rate = nan; }),
            "run: log_rate: must be a finite number in (0, 100000] Hz, got nan");
  EXPECT_EQ(with([&](RunSettings& s) { s.noise = nan; }),
            "run: noise: must be a finite number in [0, 100] output tolerances, got nan");
  EXPECT_EQ(with([&](RunSettings& s) { s.disturbance = inf; }),
            "run: disturbance: must be a finite number in [0, 0.5] m or rad, got inf");
  EXPECT_EQ(with([](RunSettings& s) { s.watchdog_deadline = 1e9; }),
            "run: watchdog_deadline: must be a finite number in [0, 10] s, got 1e+09");
  EXPECT_EQ(with([&](RunSettings& s) { s.progress_interval = -1; }),
            "run: progress_interval: must be a finite number in [0, 1e+06] s, got -1");
  EXPECT_EQ(with([&](RunSettings& s) { s.gains["a.force_z"] = nan; }),
            "run: gains a.force_z: must be a finite number in [0, 10000] 1/s, got nan");
  EXPECT_EQ(with([&](RunSettings& s) { s.teach["a.z"] = nan; }),
            "run: teach a.z: must be a finite number in [-1000, 1000] m or rad, got nan");
  EXPECT_EQ(with([&](RunSettings& s) { s.teach["a.z"] = 2e3; }),
            "run: teach a.z: must be a finite number in [-1000, 1000] m or rad, got 2000");
  EXPECT_EQ(with([&](RunSettings& s) { s.uncertainty["workpiece.x"] = 3; }),
            "run: uncertainty workpiece.x: must be a finite number in [-0.5, 0.5] m or rad, got 3");
  EXPECT_EQ(with([&](RunSettings& s) {
              s.blackouts.push_back({{"b.u"}, nan, 1});
            }),
            "run: blackouts b.u: FROM must be a finite number in [0, 1e+06] s, got nan");
  EXPECT_EQ(with([&](RunSettings& s) {
              s.blackouts.push_back({{"b.u"}, 2, 1});
            }),
            "run: blackouts b.u: TO 1 s is before FROM 2 s");
  EXPECT_EQ(with([&](RunSettings& s) { s.start_offset.assign(9, inf); }),
            "run: start_offset: must be a finite number in [-1000, 1000] m or rad, got inf");
  EXPECT_EQ(with([](RunSettings& s) { s.log_rate = 2000; }), "run: log_rate 2000 Hz is above rate 1000 Hz");
  EXPECT_EQ(with([](RunSettings& s) { s.ring_capacity = 1; }),
            "run: ring_capacity: must be in [2, 16777216] records, got 1");
  EXPECT_EQ(with([&](RunSettings& s) { s.limits.joint_velocity = nan; }),
            "run: limits.joint_velocity: must be a finite number in (0, 100] rad/s, got nan");
  EXPECT_EQ(with([&](RunSettings& s) { s.limits.wheel_acceleration = 0; }),
            "run: limits.wheel_acceleration: must be a finite number in (0, 100000] rad/s^2, got 0");
  EXPECT_EQ(with([&](RunSettings& s) { s.limits.actuators["arm.q1"].velocity = -1; }),
            "run: limits.actuators.arm.q1.velocity: must be a finite number in (0, 100] rad/s, got -1");
  EXPECT_EQ(
      with([&](RunSettings& s) { s.limits.actuators["arm.q1"].acceleration = inf; }),
      "run: limits.actuators.arm.q1.acceleration: must be a finite number in (0, 100000] rad/s^2, got inf");
  // The products that size the run and the time series it keeps in memory.
  EXPECT_EQ(
      with([](RunSettings& s) { s.seconds = 3000; }),
      "run: seconds 3000 x log_rate 100 Hz = 300000 rows of the time series, at most 250000 (lower the log "
      "rate)");
  EXPECT_EQ(with([](RunSettings& s) {
              s.seconds = 1e6;
              s.rate = 1e5;
              s.log_rate = 0.1;
            }),
            "run: seconds 1e+06 x rate 100000 Hz = 1e+11 cycles, at most 1e+09");
  // `tasc run` names its options.
  RunSettings s;
  s.seconds = 1e9;
  EXPECT_EQ(invalid(s, tasc::loop::SettingNames::options),
            "run: --seconds: must be a finite number in (0, 1e+06] s, got 1e+09");
}

// The command limits hold in every cycle: velocities (scaled together, so one actuator is at
// its limit while they bind) and the change per cycle (acceleration x period); per actuator
// over its kind's; an unknown actuator is named with the known ones.
TEST(ClosedLoop, CommandLimitsHoldEveryCycle) {
  RunSettings s;
  s.seconds = 1.5;
  s.rate = 500;
  s.log_rate = 500;  // a row per cycle: consecutive rows are consecutive commands
  s.limits.joint_velocity = 0.05;
  s.limits.joint_acceleration = 0.5;
  s.limits.wheel_velocity = 0.4;
  s.limits.actuators["arm.q2"].velocity = 0.02;
  s.limits.actuators["wheel.right"].acceleration = 0.3;
  const RunResult r = run_simulation(s);
  const double dt = 1.0 / s.rate;
  double reached = 0;  // the largest |cmd| / limit
  for (int j = 0; j < 8; ++j) {
    const bool wheel = j >= 6;
    const double v_max = j == 1 ? 0.02 : wheel ? 0.4 : 0.05;
    const double a_max = j == 7 ? 0.3 : wheel ? 20.0 : 0.5;
    const std::vector<double> cmd = r.column("cmd." + std::to_string(j));
    ASSERT_EQ(cmd.size(), r.rows());
    double previous = 0;
    for (size_t k = 0; k < cmd.size(); ++k) {
      ASSERT_LE(std::abs(cmd[k]), v_max * (1 + 1e-12)) << "cmd." << j << " row " << k;
      ASSERT_LE(std::abs(cmd[k] - previous), a_max * dt * (1 + 1e-9) + 1e-15) << "cmd." << j << " row " << k;
      previous = cmd[k];
      reached = std::max(reached, std::abs(cmd[k]) / v_max);
    }
  }
  EXPECT_GT(reached, 0.999);  // the limits bind in this run (else the test shows nothing)

  RunSettings bad;
  bad.seconds = 0.1;
  bad.limits.actuators["arm.q7"].velocity = 1;
  try {
    (void)run_simulation(bad);
    ADD_FAILURE() << "an unknown actuator was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "run: limits: task 'rosta' has no actuator named 'arm.q7' (known: arm.q1, arm.q2, arm.q3, arm.q4, "
        "arm.q5, arm.q6, wheel.left, wheel.right)");
  }
}

TEST(ClosedLoop, SensorTimingsAreValidatedByFieldOrByOption) {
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

TEST(ClosedLoop, RunSimulationValidatesItsSettings) {
  // What Python and C callers get: run_simulation checks before it runs (a NaN noise used to
  // run to the end, NaN in every sensor).
  RunSettings s;
  s.seconds = 0.01;
  s.noise = std::numeric_limits<double>::quiet_NaN();
  try {
    tasc::loop::run_simulation(s);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "run: noise: must be a finite number in [0, 100] output tolerances, got nan");
  }
}

}  // namespace
