// The closed loop on hal::RobotHardware: the built-in sim backend and the same backend
// from a hal configuration file give the same run, and the watchdog's zero command from
// the monitor thread reaches the hardware (its stop request) while a read hangs.
#include <gtest/gtest.h>
#include <tasc/loop/closed_loop.hpp>

#include <rosta/rosta.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

namespace {

using tasc::loop::RobotLayout;
using tasc::loop::RunResult;
using tasc::loop::RunSettings;
using Rosta = tasc::tasks::rosta::Task;

/// A test's own backend in the built-in sim's place: drives in task order, every measurement
/// from the simulated world.
tasc::loop::BoundHardware built_in(std::unique_ptr<tasc::hal::RobotHardware> hw) {
  tasc::loop::BoundHardware b;
  for (int j = 0; j < hw->drive_count(); ++j) b.drive_of_actuator.push_back(j);
  b.hw = std::move(hw);
  b.built_in = true;
  return b;
}

TEST(ClosedLoopHardware, SimFromAHalFileIsTheBuiltInSim) {
  RunSettings s;
  s.seconds = 5;  // converged after ~3 s
  const RunResult builtin = tasc::loop::run_simulation(s);
  s.hal_config = std::string(TASC_SOURCE_DIR) + "/hal/config/sim.yaml";
  const RunResult file = tasc::loop::run_simulation(s);
  EXPECT_EQ(builtin.hardware.backend, "sim");
  EXPECT_EQ(file.hardware.config, s.hal_config);
  ASSERT_EQ(file.outputs.size(), builtin.outputs.size());
  for (size_t i = 0; i < file.outputs.size(); ++i)
    EXPECT_EQ(file.outputs[i].final, builtin.outputs[i].final) << file.outputs[i].name;
  ASSERT_EQ(file.hardware.drive_positions.size(), 8u);
  EXPECT_EQ(file.hardware.drive_positions, builtin.hardware.drive_positions);
  // The last row's chi_q are the drive positions the hardware reported (joints).
  const size_t last = file.rows() - 1;
  EXPECT_EQ(file.at(last, "q.arm.q1"), file.hardware.drive_positions[0]);
  EXPECT_TRUE(file.converged);
}

// The sim backend with one read that hangs (a stuck bus driver).
class HangingSim : public tasc::hal::SimBackend {
 public:
  using SimBackend::SimBackend;
  static inline std::atomic<int> reads{0};
  static inline std::atomic<bool> moved_after_stop{false}, honoured{false};
  static inline double frozen[8] = {};

 protected:
  bool on_read(std::int64_t now_ns) override {
    if (++reads == 300) std::this_thread::sleep_for(std::chrono::milliseconds(150));
    return SimBackend::on_read(now_ns);
  }
  bool on_write(std::int64_t now_ns, std::span<const double> v) override {
    if (state() == tasc::hal::LifecycleState::error) {
      if (!honoured.exchange(true))
        for (int i = 0; i < 8; ++i) frozen[i] = drive(i).position;
      for (double x : v) moved_after_stop = moved_after_stop || x != 0.0;
    }
    return SimBackend::on_write(now_ns, v);
  }
};

tasc::loop::BoundHardware open_hanging(const RunSettings&, const RobotLayout& l) {
  return built_in(std::make_unique<HangingSim>(tasc::hal::SimulatedRobotConfig{
      .joints = l.joints, .cart = l.cart, .wheel_radius = l.wheel_radius, .track = l.track}));
}

// Drives are bound to the task's coordinates by name, never by order: the joints listed in
// another order (and the measurements too) give the same run, bit for bit; the hardware's
// drive positions come back in the file's order (joints as listed, then the wheels).
TEST(ClosedLoopHardware, DrivesAreBoundByNameNotByOrder) {
  RunSettings s;
  s.seconds = 5;
  const RunResult builtin = tasc::loop::run_simulation(s);
  s.hal_config = std::string(TASC_SOURCE_DIR) + "/tests/hal/configs/shuffled_drives.yaml";
  const RunResult file = tasc::loop::run_simulation(s);
  ASSERT_EQ(file.outputs.size(), builtin.outputs.size());
  for (size_t i = 0; i < file.outputs.size(); ++i)
    EXPECT_EQ(file.outputs[i].final, builtin.outputs[i].final) << file.outputs[i].name;
  EXPECT_TRUE(file.converged);
  // The file: joint4, joint1, joint6, joint3, joint2, joint5, then left and right wheel.
  const size_t task_joint_of_drive[8] = {3, 0, 5, 2, 1, 4, 6, 7};
  ASSERT_EQ(file.hardware.drive_positions.size(), 8u);
  for (size_t d = 0; d < 8; ++d)
    EXPECT_EQ(file.hardware.drive_positions[d], builtin.hardware.drive_positions[task_joint_of_drive[d]])
        << d;
  EXPECT_EQ(file.data, builtin.data);  // the whole time series
}

TEST(ClosedLoopHardware, WatchdogZeroIsTheHardwaresStopRequest) {
  RunSettings s;
  s.seconds = 1;
  s.realtime = true;
  s.rt.warn = false;
  s.watchdog_deadline = 0.05;
  const RunResult r = tasc::loop::ClosedLoop<Rosta>(s, &open_hanging).run();
  EXPECT_GE(HangingSim::reads.load(), 300);
  EXPECT_TRUE(r.realtime.report.faults & tasc::realtime::kFaultReadDeadline) << r.realtime.report.faults;
  EXPECT_FALSE(r.converged);
  // The hardware took the stop request: error, "stop requested", and only zero after it.
  EXPECT_NE(r.hardware.fault.find("stop requested"), std::string::npos) << r.hardware.fault;
  ASSERT_TRUE(HangingSim::honoured.load());
  EXPECT_FALSE(HangingSim::moved_after_stop.load());
  ASSERT_EQ(r.hardware.drive_positions.size(), 8u);
  for (int i = 0; i < 8; ++i)
    EXPECT_EQ(r.hardware.drive_positions[static_cast<size_t>(i)], HangingSim::frozen[i]) << i;
}

// A sim that runs on CLOCK_MONOTONIC like a bus and answers late (its first readings are
// not fresh), recording the time of every write: the hardware's view of the SYNC schedule.
class BusLikeSim : public tasc::hal::SimBackend {
 public:
  using SimBackend::SimBackend;
  bool needs_monotonic_time() const override { return true; }
  tasc::hal::DriveFeedback drive(int i) const override {
    tasc::hal::DriveFeedback f = SimBackend::drive(i);
    f.valid = f.valid && reads > 3;
    return f;
  }
  static inline int reads = 0;
  static inline std::vector<std::int64_t> writes;

 protected:
  bool on_read(std::int64_t now_ns) override {
    ++reads;
    return SimBackend::on_read(now_ns);
  }
  bool on_write(std::int64_t now_ns, std::span<const double> v) override {
    if (writes.size() < writes.capacity()) writes.push_back(now_ns);
    return SimBackend::on_write(now_ns, v);
  }
};

tasc::loop::BoundHardware open_bus_like(const RunSettings&, const RobotLayout& l) {
  return built_in(std::make_unique<BusLikeSim>(tasc::hal::SimulatedRobotConfig{
      .joints = l.joints, .cart = l.cart, .wheel_radius = l.wheel_radius, .track = l.track}));
}

// issue 11: the bus fell silent between the start phase and the first real-time cycle (the
// runner's set-up -- memory lock, prefault, threads -- ran in between). Now the set-up runs
// before the hardware starts and the first period follows the last start-phase write by
// exactly one period: the write times (what a bus sends SYNC at) never leave a gap longer
// than a period across the handover. Margin: one more period (the kernel's start after the
// last start-phase write takes about a millisecond; if it took longer than the period, one
// more zero cycle would go out after it): no gap above two periods, where the runner's set-up
// in between used to leave 150-250 ms at 10 Hz (PeriodicRunner.StartAtSchedulesPeriodZero...
// checks the schedule itself exactly).
TEST(ClosedLoopHardware, NoGapInTheWritesAcrossTheHandoverToTheLoop) {
  BusLikeSim::writes.reserve(1000);
  RunSettings s;
  s.seconds = 0.5;
  s.rate = 10;
  s.log_rate = 10;
  s.realtime = true;
  s.rt.warn = false;
  const RunResult r = tasc::loop::ClosedLoop<Rosta>(s, &open_bus_like).run();
  const auto& w = BusLikeSim::writes;
  ASSERT_GE(w.size(), 8u);  // start-phase zero writes (not fresh), then the loop's
  const std::int64_t period = 100'000'000;
  for (std::size_t i = 1; i < w.size(); ++i) {
    EXPECT_GT(w[i] - w[i - 1], 0) << i;
    EXPECT_LE(w[i] - w[i - 1], 2 * period)
        << "a gap of " << (w[i] - w[i - 1]) * 1e-6 << " ms before write " << i;
  }
  EXPECT_GE(r.cycles, 1);
  EXPECT_GT(w.size(), 3u + static_cast<std::size_t>(r.cycles) - 1);  // the loop's writes are in
}

TEST(ClosedLoopHardware, HalConfigWithoutLoaderSupportIsAnError) {
  RunSettings s;
  s.hal_config = "robot.yaml";
  EXPECT_THROW(tasc::loop::ClosedLoop<Rosta>{s}, std::invalid_argument);
}

}  // namespace
