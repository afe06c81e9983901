// The simulated world room (kernel/sim): the one world every simulation uses, its settings'
// errors, the sensor timing (frame rate and latency, held between frames, capture stamps),
// and the world as a hal measurement source on the sim backend.
#include <gtest/gtest.h>

#include <rosta/rosta.hpp>
#include <tasc/hal/sim_backend.hpp>
#include <tasc/names.hpp>
#include <tasc/sim/world.hpp>
#include <tasc/sim/world_source.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace tasc;
using Rosta = tasc::tasks::rosta::Task;
using World = sim::SimulatedWorld<Rosta>;

std::string error_of(const sim::WorldSettings& s) {
  try {
    World w(s);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

/// chi_q along a slow ramp from the start, so that every cycle reads something new.
Rosta::VectorQ q_at(const World& w, int k) {
  Rosta::VectorQ q = w.start();
  for (int i = 0; i < 6; ++i) q[i] += 2e-5 * k * (i % 2 ? -1.0 : 1.0);
  return q;
}

TEST(SimulatedWorld, DefaultsAreTheRunsWorld) {
  World w;
  // The default start offset: the fixed offset on the arm, 0.15 m, 0.1 m, 0.1 rad on the cart.
  const double arm[6] = {0.06, -0.08, 0.1, 0.05, -0.08, 0.1};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(w.start()[i] - w.taught().q[i], arm[i], 1e-15) << i;
  EXPECT_NEAR(w.start()[Rosta::drive_x] - w.taught().q[Rosta::drive_x], 0.15, 1e-15);
  // The disturbance draw: within +-0.005 of nominal, and not nominal.
  const Rosta::VectorU d = w.true_uncertainty() - w.nominal_uncertainty();
  EXPECT_LE(d.cwiseAbs().maxCoeff(), 0.005);
  EXPECT_GT(d.cwiseAbs().maxCoeff(), 0.0);
  // The taught pose: the contact pressed 5 mm, its force the target of a.force_z.
  EXPECT_TRUE(w.taught().ok);
  const int fz = names::output(Rosta::info(), "a.force_z");
  EXPECT_EQ(w.targets()[fz], w.taught().z[Rosta::output_measurement[static_cast<size_t>(fz)]]);
  EXPECT_EQ(w.free(), (std::vector<int>{0, 1, 2, 3, 4, 5}));
}

TEST(SimulatedWorld, NamedOffsetsReplaceTheDraw) {
  sim::WorldSettings s;
  const std::string name = Rosta::info().uncertainty[2].name;
  s.uncertainty[name] = 0.004;
  World w(s);
  EXPECT_DOUBLE_EQ(w.true_uncertainty()[2], w.nominal_uncertainty()[2] + 0.004);
}

TEST(SimulatedWorld, SettingErrorsNameWhatIsWrong) {
  sim::WorldSettings s;
  s.context = "run";
  s.uncertainty["nope"] = 0.001;
  EXPECT_EQ(error_of(s), "run: task 'rosta' has no uncertainty coordinate named 'nope'");
  s = {};
  s.blackouts.push_back({{"zz"}, 0, 1});
  EXPECT_EQ(error_of(s), "world: blackout names 'zz', which matches no measurement");
  s = {};
  s.timing.push_back({{"zz"}, 30, 0.04});
  EXPECT_EQ(error_of(s), "world: sensor timing names 'zz', which matches no measurement");
  s = {};
  s.timing.push_back({{"b"}, 0, 0.04});
  EXPECT_NE(error_of(s).find("the rate must be > 0 Hz"), std::string::npos) << error_of(s);
  s = {};
  s.timing.push_back({{"b"}, 30, -1});
  EXPECT_NE(error_of(s).find("the latency >= 0 s"), std::string::npos) << error_of(s);
  s = {};
  s.timing.push_back({{"b"}, 30, 0.04});
  s.timing.push_back({{"b"}, 10, 0.0});
  EXPECT_NE(error_of(s).find("twice"), std::string::npos) << error_of(s);
  s = {};
  s.start_offset = {1.0, 2.0};
  EXPECT_EQ(error_of(s), "world: the start offset needs 9 values");
  s = {};
  s.disturbance = -1;
  EXPECT_EQ(error_of(s), "world: disturbance and noise must be >= 0");
}

// A camera at 30 Hz with 40 ms latency, the loop at 1 kHz: at cycle time t the camera's
// measurements read the frame captured at the last frame time t_c <= t - 40 ms, stamped
// t_c on the hardware clock, held between frames; the other measurements read now.
TEST(SimulatedWorld, SensorTimingDeliversTheLastFrameOneLatencyLateAndHoldsIt) {
  const std::vector<int> camera = names::measurement_group(Rosta::info(), "b");
  ASSERT_FALSE(camera.empty());
  sim::WorldSettings s;
  s.timing.push_back({{"b"}, 30.0, 0.040});
  World delayed(s);
  World instant{sim::WorldSettings{}};  // the same world, every sensor read now

  const std::int64_t clock0 = 5'000'000'000;  // the hardware clock at world time 0
  const int cycles = 300;
  std::vector<Rosta::VectorZ> z_now(cycles);
  std::vector<std::array<bool, Rosta::nz>> valid_now(cycles);
  int deliveries = 0;
  double last_stamp = -1;
  for (int k = 0; k < cycles; ++k) {
    const double t = k * 1e-3;
    const std::int64_t now = clock0 + k * 1'000'000;
    const Rosta::VectorQ q = q_at(delayed, k);
    sim::Readings<Rosta> r, ri;
    ASSERT_TRUE(delayed.measure(q, t, now, r));
    ASSERT_TRUE(instant.measure(q, t, now, ri));
    z_now[static_cast<size_t>(k)] = ri.z;
    valid_now[static_cast<size_t>(k)] = ri.valid;
    // The others: now, stamped now.
    for (int i = 0; i < Rosta::nz; ++i) {
      if (std::find(camera.begin(), camera.end(), i) != camera.end()) continue;
      EXPECT_EQ(r.z[i], ri.z[i]) << k << " " << i;
      EXPECT_EQ(r.stamp_ns[static_cast<size_t>(i)], now);
    }
    // The camera: the frame of the last frame time t_c <= t - latency, captured by the first
    // cycle at or after t_c.
    const double since = t - 0.040;
    for (int i : camera) {
      const auto m = static_cast<size_t>(i);
      if (since < -1e-12) {
        EXPECT_FALSE(r.valid[m]) << "no frame has arrived at t " << t;
        continue;
      }
      const long long frame = static_cast<long long>(std::floor(since * 30.0 + 1e-9));
      const double t_c = static_cast<double>(frame) / 30.0;
      const int captured = static_cast<int>(std::ceil(t_c * 1e3 - 1e-6));
      EXPECT_EQ(r.valid[m], valid_now[static_cast<size_t>(captured)][m]) << k;
      EXPECT_EQ(r.z[i], z_now[static_cast<size_t>(captured)][i]) << "t " << t << " frame " << frame;
      EXPECT_EQ(r.stamp_ns[m], now - std::llround((t - t_c) * 1e9)) << k;
      if (i == camera.front() && t_c != last_stamp) ++deliveries, last_stamp = t_c;
    }
  }
  // 0.3 s: frames 0..7 delivered (frame 7 at 233 ms arrives at 273 ms), each held ~33 cycles.
  EXPECT_EQ(deliveries, 8);
}

TEST(SimulatedWorld, BlackoutsHideTheirMeasurementsInTheirInterval) {
  const std::vector<int> camera = names::measurement_group(Rosta::info(), "c");
  ASSERT_FALSE(camera.empty());
  sim::WorldSettings s;
  s.blackouts.push_back({{"c"}, 0.01, 0.02});
  World w(s);
  sim::Readings<Rosta> r;
  ASSERT_TRUE(w.measure(w.start(), 0.015, 15'000'000, r));
  for (int i : camera) EXPECT_FALSE(r.valid[static_cast<size_t>(i)]);
  ASSERT_TRUE(w.measure(w.start(), 0.02, 20'000'000, r));
  std::array<bool, Rosta::nz> v{};
  Rosta::VectorZ z;
  ASSERT_TRUE(w.measure_now(w.start(), z, v));
  for (int i : camera) EXPECT_EQ(r.valid[static_cast<size_t>(i)], v[static_cast<size_t>(i)]);
}

// The world behind the hardware boundary: WorldSource on the sim backend samples what the
// world measures at the backend's drive positions and cart pose.
TEST(WorldSource, SamplesWhatTheWorldMeasuresAtTheSimBackendsPositions) {
  World world;
  World reference;  // the same world, asked directly
  const auto P = Rosta::default_parameters();
  hal::SimBackend backend(hal::SimulatedRobotConfig{
      .joints = 6, .cart = true, .wheel_radius = Rosta::wheel_radius(P), .track = Rosta::track(P)});
  ASSERT_TRUE(backend.configure() && backend.activate() && backend.read(0));
  std::array<double, 8> start{};
  for (size_t k = 0; k < 6; ++k) start[k] = world.start()[world.free()[k]];
  ASSERT_TRUE(backend.set_initial_positions(start));
  ASSERT_TRUE(backend.read(0));
  const auto wp = world_pose_from_cart_coordinates(
      world.start()[Rosta::drive_x], world.start()[Rosta::drive_y], world.start()[Rosta::drive_psi]);
  ASSERT_TRUE(backend.set_cart_pose(wp[0], wp[1], wp[2], 0));

  sim::WorldSource<Rosta> source(world, backend);
  EXPECT_EQ(source.name(), "world");
  ASSERT_EQ(source.value_count(), Rosta::nz);
  for (int k = 0; k < Rosta::nz; ++k)
    EXPECT_EQ(source.value_name(k), Rosta::info().measurements[static_cast<size_t>(k)].name);

  std::array<hal::MeasurementReading, Rosta::nz> out{};
  std::array<double, 8> velocity{0.05, -0.05, 0.02, 0, 0, 0, 0.3, 0.2};
  int valid = 0;
  for (int k = 0; k < 20; ++k) {
    const std::int64_t now = k * 1'000'000;
    ASSERT_TRUE(backend.read(now));
    source.sample(now, out);
    const Rosta::VectorQ q = sim::chi_q_from_hardware<Rosta>(backend, reference.free());
    sim::Readings<Rosta> r;
    ASSERT_TRUE(reference.measure(q, k * 1e-3, now, r));
    for (int i = 0; i < Rosta::nz; ++i) {
      const auto m = static_cast<size_t>(i);
      EXPECT_EQ(out[m].value, r.z[i]) << k << " " << i;
      EXPECT_EQ(out[m].valid, r.valid[m]) << k << " " << i;
      EXPECT_EQ(out[m].stamp_ns, now);
      valid += out[m].valid ? 1 : 0;
    }
    ASSERT_TRUE(backend.write(now, velocity));  // the robot moves: the readings change
  }
  EXPECT_GT(valid, 0);
  // chi_q read back from the backend is the world's start (joints put there, odometry set).
  const Rosta::VectorQ q0 = sim::chi_q_from_hardware<Rosta>(backend, world.free());
  EXPECT_GT((q0 - world.start()).cwiseAbs().maxCoeff(), 0.0) << "the robot moved";
}

}  // namespace
