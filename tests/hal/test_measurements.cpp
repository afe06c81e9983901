// RobotHardware's measurement channels: sources added to a backend (here the sim backend and
// a small source of the test's own, values and stamps it sets), bound to task measurement
// names (errors naming file:line:col and field), sampled in read() after the drives; ages and
// validity (stale and future stamps), start/stop with the lifecycle, a source's fault stops
// the drives, and no allocation in read().
#include <gtest/gtest.h>
#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/sim_backend.hpp>
#include <tasc/realtime/allocation_counter.hpp>

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {
using namespace tasc::hal;

/// A source whose readings the test sets; it counts what the hardware does with it.
class TestSource : public MeasurementSource {
 public:
  TestSource(std::string name, std::vector<std::string> values)
      : name_(std::move(name)), names_(std::move(values)) {
    readings.resize(names_.size());
  }
  std::string_view name() const override { return name_; }
  int value_count() const override { return static_cast<int>(names_.size()); }
  std::string_view value_name(int k) const override { return names_[static_cast<std::size_t>(k)]; }
  bool start(std::string& error) override {
    ++starts;
    if (!start_error.empty()) error = start_error;
    return start_error.empty();
  }
  void stop() override { ++stops; }
  void sample(std::int64_t now_ns, std::span<MeasurementReading> out) override {
    ++samples;
    last_sample_ns = now_ns;
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = readings[k];
  }
  bool faulted() const override { return !fault.empty(); }
  const char* fault_text() const override { return fault.c_str(); }

  std::vector<MeasurementReading> readings;
  std::string fault, start_error;
  int starts = 0, stops = 0, samples = 0;
  std::int64_t last_sample_ns = -1;

 private:
  std::string name_;
  std::vector<std::string> names_;
};

SimBackend sim() {
  return SimBackend(SimulatedRobotConfig{.joints = 2, .cart = false, .wheel_radius = 0.1, .track = 0.5});
}

MeasurementBinding binding(std::string m, std::string s, std::string v, std::int64_t max_age_ns = 0) {
  return {m, s, v, max_age_ns, "robot.yaml:7:3", "measurements." + m};
}

constexpr std::int64_t kMs = 1'000'000;

TEST(Measurements, BoundByNameAndSampledInRead) {
  SimBackend hw = sim();
  TestSource ft("ft", {"fx", "fy", "fz"}), laser("laser", {"range"});
  std::string e;
  ASSERT_TRUE(hw.add_source(ft, e)) << e;
  ASSERT_TRUE(hw.add_source(laser, e)) << e;
  // The order of the bindings, not of the sources or values.
  ASSERT_TRUE(
      hw.bind_measurements({binding("d.range", "laser", "range"), binding("a.force_z", "ft", "fz")}, e))
      << e;
  ASSERT_EQ(hw.measurement_count(), 2);
  EXPECT_EQ(hw.measurement_name(0), "d.range");
  EXPECT_EQ(hw.measurement_name(1), "a.force_z");
  EXPECT_EQ(hw.measurement_index("a.force_z"), 1);
  EXPECT_EQ(hw.measurement_index("a.force_x"), -1);
  ASSERT_TRUE(hw.configure() && hw.activate());
  EXPECT_EQ(ft.starts, 1);
  ft.readings[2] = {12.5, 10 * kMs, true};
  ft.readings[0] = {-1, 10 * kMs, true};
  laser.readings[0] = {0.3, 9 * kMs, true};
  ASSERT_TRUE(hw.read(10 * kMs));
  EXPECT_EQ(ft.samples, 1);
  EXPECT_EQ(ft.last_sample_ns, 10 * kMs);
  EXPECT_EQ(hw.measurement(1).value, 12.5);
  EXPECT_TRUE(hw.measurement(1).valid);
  EXPECT_EQ(hw.measurement(1).stamp_ns, 10 * kMs);
  EXPECT_EQ(hw.measurement(0).value, 0.3);
  EXPECT_EQ(hw.measurement_age_ns(0), 1 * kMs);
  EXPECT_EQ(hw.measurement_age_ns(1), 0);
  // The source's own verdict passes through.
  ft.readings[2].valid = false;
  ASSERT_TRUE(hw.read(11 * kMs));
  EXPECT_FALSE(hw.measurement(1).valid);
  ASSERT_TRUE(hw.deactivate());
  EXPECT_EQ(ft.stops, 1);
  EXPECT_EQ(laser.stops, 1);
}

// A silent sensor goes invalid once its reading is older than the max age, and is valid
// again when fresh readings return. Time is the test's own (the reads' now).
TEST(Measurements, StaleReadingsAreInvalidAndComeBack) {
  SimBackend hw = sim();
  TestSource ft("ft", {"fz"});
  std::string e;
  ASSERT_TRUE(hw.add_source(ft, e));
  ASSERT_TRUE(
      hw.bind_measurements({binding("a.force_z", "ft", "fz", 10 * kMs), binding("a.any", "ft", "fz", 0)}, e));
  ASSERT_TRUE(hw.configure() && hw.activate());
  ft.readings[0] = {1.0, 100 * kMs, true};
  for (std::int64_t t = 100; t <= 110; ++t) {  // age 0..10 ms: valid (the limit included)
    ASSERT_TRUE(hw.read(t * kMs));
    EXPECT_TRUE(hw.measurement(0).valid) << t;
  }
  ASSERT_TRUE(hw.read(111 * kMs));  // 11 ms old: invalid, the value and stamp kept for diagnostics
  EXPECT_FALSE(hw.measurement(0).valid);
  EXPECT_EQ(hw.measurement(0).value, 1.0);
  EXPECT_EQ(hw.measurement_age_ns(0), 11 * kMs);
  EXPECT_TRUE(hw.measurement(1).valid);  // max age 0: no limit
  ASSERT_TRUE(hw.read(500 * kMs));
  EXPECT_FALSE(hw.measurement(0).valid);
  ft.readings[0] = {2.0, 499 * kMs, true};  // the sensor speaks again
  ASSERT_TRUE(hw.read(501 * kMs));
  EXPECT_TRUE(hw.measurement(0).valid);
  EXPECT_EQ(hw.measurement(0).value, 2.0);
}

TEST(Measurements, StampsFromTheFutureAndNonFiniteValuesAreInvalid) {
  SimBackend hw = sim();
  TestSource ft("ft", {"fz"});
  std::string e;
  ASSERT_TRUE(hw.add_source(ft, e));
  ASSERT_TRUE(hw.bind_measurements({binding("a.force_z", "ft", "fz", 10 * kMs)}, e));
  ASSERT_TRUE(hw.configure() && hw.activate());
  ft.readings[0] = {1.0, 100 * kMs, true};
  ASSERT_TRUE(hw.read(100 * kMs));
  ft.readings[0] = {1.0, 104 * kMs, true};  // one read period (2 ms) ahead: clock granularity, valid
  ASSERT_TRUE(hw.read(102 * kMs));
  EXPECT_TRUE(hw.measurement(0).valid);
  ft.readings[0] = {1.0, 110 * kMs, true};  // 6 ms ahead of now with a 2 ms period: a wrong clock
  ASSERT_TRUE(hw.read(104 * kMs));
  EXPECT_FALSE(hw.measurement(0).valid);
  EXPECT_EQ(hw.measurement_age_ns(0), -6 * kMs);
  ft.readings[0] = {std::nan(""), 106 * kMs, true};  // a source that calls NaN valid: still not
  ASSERT_TRUE(hw.read(106 * kMs));
  EXPECT_FALSE(hw.measurement(0).valid);
}

TEST(Measurements, BindingErrorsNameFileLineAndField) {
  SimBackend hw = sim();
  TestSource ft("ft", {"fx", "fz"}), cam("camera", {"u0"});
  std::string e;
  ASSERT_TRUE(hw.add_source(ft, e) && hw.add_source(cam, e));
  EXPECT_FALSE(hw.bind_measurements({binding("a.force_z", "fts", "fz")}, e));
  EXPECT_EQ(e,
            "robot.yaml:7:3: error: field 'measurements.a.force_z.sensor': unknown sensor 'fts' (known: ft, "
            "camera)");
  EXPECT_FALSE(hw.bind_measurements({binding("a.force_z", "ft", "fy")}, e));
  EXPECT_EQ(e,
            "robot.yaml:7:3: error: field 'measurements.a.force_z.value': sensor 'ft' has no value 'fy' (its "
            "values: "
            "fx, fz)");
  MeasurementBinding second = binding("a.force_z", "ft", "fx");
  second.where = "robot.yaml:8:3";
  EXPECT_FALSE(hw.bind_measurements({binding("a.force_z", "ft", "fz"), second}, e));
  EXPECT_EQ(
      e,
      "robot.yaml:8:3: error: field 'measurements.a.force_z': measurement 'a.force_z' bound twice (first at "
      "robot.yaml:7:3)");
  // Every problem, one per line; nothing is bound by a failed call.
  EXPECT_FALSE(hw.bind_measurements({binding("a", "x", "fz"), binding("b", "ft", "y")}, e));
  EXPECT_NE(e.find("'measurements.a.sensor'"), std::string::npos) << e;
  EXPECT_NE(e.find("\nrobot.yaml:7:3: error: field 'measurements.b.value'"), std::string::npos) << e;
  EXPECT_EQ(hw.measurement_count(), 0);
  // Too many.
  std::vector<MeasurementBinding> many;
  for (int i = 0; i <= kMaxMeasurements; ++i) many.push_back(binding("m" + std::to_string(i), "ft", "fz"));
  EXPECT_FALSE(hw.bind_measurements(many, e));
  EXPECT_NE(e.find("at most 64"), std::string::npos) << e;
  // Only before configure().
  ASSERT_TRUE(hw.configure());
  EXPECT_FALSE(hw.bind_measurements({binding("a.force_z", "ft", "fz")}, e));
  EXPECT_NE(e.find("before configure()"), std::string::npos) << e;
}

TEST(Measurements, AddSourceRules) {
  SimBackend hw = sim();
  TestSource a("ft", {"fz"}), b("ft", {"x"});
  std::string e;
  ASSERT_TRUE(hw.add_source(a, e));
  EXPECT_FALSE(hw.add_source(b, e));
  EXPECT_EQ(e, "sensor 'ft': a source of this name was added already");
  std::vector<std::unique_ptr<TestSource>> more;
  for (int i = 1; i < kMaxSources; ++i)
    ASSERT_TRUE(hw.add_source(
        std::make_unique<TestSource>("s" + std::to_string(i), std::vector<std::string>{"v"}), e))
        << e;
  EXPECT_EQ(hw.source_count(), kMaxSources);
  EXPECT_FALSE(hw.add_source(std::make_unique<TestSource>("one_more", std::vector<std::string>{"v"}), e));
  EXPECT_EQ(e, "sensor 'one_more': more than 16 sources");
  EXPECT_EQ(hw.find_source("s3")->name(), "s3");  // owned by the hardware
  SimBackend hw2 = sim();
  std::vector<std::string> names(kMaxSourceValues + 1, "v");
  TestSource wide("wide", names);
  EXPECT_FALSE(hw2.add_source(wide, e));
  EXPECT_EQ(e, "sensor 'wide': 65 values, at most 64");
  ASSERT_TRUE(hw2.configure());
  EXPECT_FALSE(hw2.add_source(a, e));
  EXPECT_EQ(e, "sensor 'ft': sources are added before configure()");
}

// A source's fault is a fault of the hardware: error with the source's text, and from the
// same cycle's write on only zero velocity reaches the drives (as for a drive fault).
TEST(Measurements, ASourceFaultStopsTheDrivesInThatCycle) {
  SimBackend hw = sim();
  TestSource ft("ft", {"fz"});
  std::string e;
  ASSERT_TRUE(hw.add_source(ft, e));
  ASSERT_TRUE(hw.configure() && hw.activate());
  const std::vector<double> v{1.0, 1.0};
  ASSERT_TRUE(hw.read(0));
  ASSERT_TRUE(hw.write(0, v));
  ASSERT_TRUE(hw.read(100 * kMs));
  EXPECT_NEAR(hw.drive(0).position, 0.1, 1e-12);
  ft.fault = "heartbeat lost";
  EXPECT_FALSE(hw.read(200 * kMs));
  EXPECT_EQ(hw.state(), LifecycleState::error);
  EXPECT_EQ(hw.fault().text(), "sensor 'ft': heartbeat lost");
  EXPECT_FALSE(hw.write(200 * kMs, v));  // zero from this write on
  hw.read(1200 * kMs);
  EXPECT_NEAR(hw.drive(0).position, 0.2, 1e-12);  // moved until the fault's read, not after it
  EXPECT_EQ(hw.fault().text(), "sensor 'ft': heartbeat lost");
  ASSERT_TRUE(hw.safe_stop());
  EXPECT_EQ(ft.stops, 1);
}

TEST(Measurements, ASourceThatCannotStartKeepsTheHardwareFromStarting) {
  SimBackend hw = sim();
  TestSource cam("camera", {"u0"});
  cam.start_error = "topic 'features' cannot be created";
  std::string e;
  ASSERT_TRUE(hw.add_source(cam, e));
  ASSERT_TRUE(hw.configure());
  EXPECT_FALSE(hw.activate());
  EXPECT_EQ(hw.state(), LifecycleState::error);
  EXPECT_EQ(hw.fault().text(), "sensor 'camera': topic 'features' cannot be created");
  EXPECT_EQ(hw.drive(0).state, DriveState::fault);
}

// The configuration's bindings reach the hardware with their file positions.
TEST(Measurements, TheConfigurationsBindings) {
  const HalConfig c = parse_hal_config(
      "backend: sim\ndrives:\n  - {node_id: 1, coordinate: arm.q1}\nsensors:\n  - {name: world, kind: sim}\n"
      "measurements:\n  a.force_z: {sensor: world, value: fz, max_age_ms: 10}\n  d.range: {sensor: world, "
      "value: "
      "range}\n",
      "robot.yaml");
  SimBackend hw(c);
  TestSource world("world", {"fz"});
  std::string e;
  ASSERT_TRUE(hw.add_source(world, e));
  EXPECT_FALSE(hw.bind_measurements(c.measurement_bindings(), e));
  EXPECT_EQ(
      e,
      "robot.yaml:8:3: error: field 'measurements.d.range.value': sensor 'world' has no value 'range' (its "
      "values: fz)");
}

TEST(Measurements, ReadDoesNotAllocate) {
  SimBackend hw = sim();
  TestSource ft("ft", {"fx", "fy", "fz"});
  std::string e;
  ASSERT_TRUE(hw.add_source(ft, e));
  ASSERT_TRUE(hw.bind_measurements({binding("a", "ft", "fz", 10 * kMs), binding("b", "ft", "fx")}, e));
  ASSERT_TRUE(hw.configure() && hw.activate());
  const std::vector<double> v{0.1, 0.1};
  ASSERT_TRUE(hw.read(0) && hw.write(0, v));
  bool ok = true;
  tasc::realtime::AllocationCounts n;
  {
    tasc::realtime::AllocationGuard guard;
    for (int k = 1; k <= 100; ++k) {
      ft.readings[2].stamp_ns = k * kMs;
      ok = hw.read(k * kMs) && hw.write(k * kMs, v) && ok;
    }
    n = guard.counts();
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(n.allocations, 0);
}

}  // namespace
