// The loop's one job here: hardware bring-up. Open the hardware (the built-in sim backend or
// the one a hal configuration names) and bind the task to it; configure and activate it,
// bring the robot to the start pose (a simulation is put there, real drives are moved there),
// cycle until every drive reads fresh, start the cart's odometry at the start pose; hand the
// bus over to the loop's first period without a gap; stop it after the last cycle. Not
// real-time.
#pragma once

#include <tasc/differential_drive.hpp>
#include <tasc/hal/sim_backend.hpp>
#include <tasc/loop/core.hpp>
#include <tasc/loop/stop.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace tasc::loop {

template <class Task>
RobotLayout LoopCore<Task>::layout() {
  RobotLayout rl;
  rl.task = Task::info().name;
  for (int j = 0; j < nq; ++j)
    if (!TaskController<Task>::is_cart_coordinate(j)) ++rl.joints;
  rl.cart = Task::has_differential_drive;
  if constexpr (Task::has_differential_drive) {
    const VectorP P = Task::default_parameters();
    rl.wheel_radius = Task::wheel_radius(P);
    rl.track = Task::track(P);
  }
  const auto& info = Task::info();
  for (int j = 0; j < nq; ++j)
    if (!TaskController<Task>::is_cart_coordinate(j))
      rl.joint_coordinates.emplace_back(info.robot[static_cast<size_t>(j)].name);
  for (int i = 0; i < nz; ++i) {
    rl.measurements.emplace_back(info.measurements[static_cast<size_t>(i)].name);
    rl.robot_measurement.push_back(Task::measurement_robot_coordinate[static_cast<size_t>(i)] >= 0);
  }
  return rl;
}

/// The world's sources (the built-in sim: every measurement; a configuration: its `kind: sim`
/// sensors), then the bindings; every task measurement gets its channel, or reads its robot
/// coordinate from chi_q.
template <class Task>
void LoopCore<Task>::bind_sensors(const BoundHardware& b) {
  std::vector<hal::MeasurementBinding> bindings = b.bindings;
  std::vector<std::string> names = b.world_sensors;
  const auto& info = Task::info();
  if (b.built_in) {
    names = {"world"};
    for (int i = 0; i < nz; ++i) {
      const std::string m = info.measurements[static_cast<size_t>(i)].name;
      bindings.push_back(
          hal::MeasurementBinding{m, "world", m, 0, "the built-in sim backend", "measurements." + m});
    }
  }
  std::string error;
  for (const auto& n : names) {
    world_sources.push_back(std::make_unique<sim::WorldSource<Task>>(*world, *hw, n, &drive_of));
    world_sources.back()->arm(false);  // from the loop's first cycle on (build())
    if (!hw->add_source(*world_sources.back(), error)) throw std::invalid_argument("run: " + error);
  }
  if (!hw->bind_measurements(bindings, error)) throw std::invalid_argument(error);
  measurement_source.assign(static_cast<size_t>(nz), "chi_q");
  for (int i = 0; i < nz; ++i) {
    const auto k = static_cast<size_t>(i);
    const std::string name = info.measurements[k].name;
    channel[k] = hw->measurement_index(name);
    last_stamp[k] = std::numeric_limits<std::int64_t>::min();
    if (channel[k] < 0 && Task::measurement_robot_coordinate[k] < 0)
      throw std::invalid_argument("run: the task's measurement '" + name + "' is bound to no sensor");
    for (const auto& m : bindings)
      if (channel[k] >= 0 && m.measurement == name) measurement_source[k] = m.sensor + "." + m.value;
  }
}

/// Opens the hardware and binds the task to it (drives, measurements): nothing moves, no bus
/// is started yet (unconfigured), so that the telemetry's layout can name what each
/// measurement is bound to before the run starts.
template <class Task>
void LoopCore<Task>::attach_hardware(OpenHardware open) {
  const RobotLayout rl = layout();
  // Without a loader only the built-in simulation (and no yaml or bus code is linked).
  BoundHardware b;
  if (open) {
    b = open(s, rl);
  } else {
    b.hw = std::make_unique<hal::SimBackend>(hal::SimulatedRobotConfig{
        .joints = rl.joints, .cart = rl.cart, .wheel_radius = rl.wheel_radius, .track = rl.track});
    for (int j = 0; j < na; ++j) b.drive_of_actuator.push_back(j);
    b.built_in = true;
  }
  hw = std::move(b.hw);
  drive_of = b.drive_of_actuator;
  drive_labels = b.drive_labels;
  drive_max_velocity = b.drive_max_velocity;
  bind_sensors(b);
  result.hardware.config = s.hal_config;
  monotonic = hw->needs_monotonic_time();
  result.hardware.backend = monotonic ? "socketcan" : "sim";
  if (const int nd = hw->drive_count(); nd != na)
    throw std::invalid_argument("run: the hardware has " + std::to_string(nd) + " drives, the task " +
                                std::to_string(na) + " commands");
}

template <class Task>
void LoopCore<Task>::lower_to_drive_limits(KernelDefaults& d) const {
  if (drive_max_velocity.empty()) return;
  const std::vector<std::string> names = actuator_names<Task>();
  const bool per = !d.actuator_velocity.empty();
  if (!per) d.actuator_velocity.assign(names.size(), 0.0);
  for (int j = 0; j < na; ++j) {
    const auto j_ = static_cast<size_t>(j);
    const bool wheel = Task::has_differential_drive && j >= na - 2;
    const double kind = wheel ? d.max_wheel_velocity : d.max_joint_velocity;
    const double limit = d.actuator_velocity[j_] > 0 ? d.actuator_velocity[j_] : kind;
    const double drive = drive_max_velocity[static_cast<size_t>(drive_of[j_])];
    if (drive > 0 && drive < limit) {
      d.actuator_velocity[j_] = drive;
      log(LogLevel::info, "run: %s: velocity limit %g rad/s, its drive's max_velocity (the run's: %g rad/s)",
          names[j_].c_str(), drive, limit);
    }
  }
}

/// Configures and activates the attached hardware and brings it to the start pose: a
/// simulation is put there, real drives are moved there (a joint-space move at half
/// the kernel's velocity limits). The cart's odometry starts at the start pose.
template <class Task>
void LoopCore<Task>::start_hardware(const VectorQ& q_start, const typename Kernel::Settings& ks) {
  const int nd = hw->drive_count();
  stop_if_requested(0, "before the hardware started");
  if (!hw->configure() || !hw->activate())  // each stops the drives itself on a failure
    throw std::runtime_error("run: the hardware did not start: " + hw->fault().text());
  const std::int64_t t0 = monotonic ? clock.now_ns() : 0;
  const std::int64_t period = static_cast<std::int64_t>(std::llround(1e9 / s.rate));
  const std::vector<double> zero(static_cast<size_t>(nd), 0.0);
  // A failure in the start phase: this cycle's write (quick stop once in error) first.
  const auto fail = [&](std::int64_t now, const std::string& what) {
    hw->write(now, zero);
    throw std::runtime_error(what);
  };
  last_write_ns = t0;  // activate() cycled until now
  if (!hw->read(t0)) fail(t0, "run: hardware: " + hw->fault().text());
  stop_if_requested(t0, "the drives enabled");
  std::vector<double> target(static_cast<size_t>(nd), 0.0);  // by drive
  const std::vector<int>& free = world->free();
  const auto drive = [&](std::size_t actuator) { return static_cast<size_t>(drive_of[actuator]); };
  for (size_t k = 0; k < free.size(); ++k) target[drive(k)] = q_start[free[k]];
  if (!hw->set_initial_positions(target)) {
    for (int j = static_cast<int>(free.size()); j < nd; ++j)  // the wheels stay where they are
      target[drive(static_cast<size_t>(j))] = hw->drive(drive_of[static_cast<size_t>(j)]).position;
    hal::MoveSettings m;
    m.period_ns = static_cast<std::int64_t>(std::llround(1e9 / s.rate));
    for (int j = 0; j < nd; ++j) m.max_velocity[drive(static_cast<size_t>(j))] = 0.5 * ks.max_velocity[j];
    m.stop_requests = s.stop_requests;
    // Real drives move: the operator confirms what will move (the bus cycles zero meanwhile).
    if (s.confirm_start_move && !confirm_start_move(start_move_plan(target, m), period))
      throw RunNotStarted(RunNotStarted::Reason::not_confirmed, "run: the start move was not confirmed");
    std::string error;
    if (!hal::move_drives_to(*hw, clock, target, m, error, &last_write_ns)) {
      if (stop_requested_now())  // it wrote quick stop
        throw RunNotStarted(RunNotStarted::Reason::stop_requested,
                            "run: stopped by " + stop_by() + " during the start move");
      throw std::runtime_error("run: moving to the start pose: " + error);  // it wrote zero / quick stop
    }
    result.hardware.start_move_seconds = static_cast<double>(clock.now_ns() - t0) * 1e-9;
  }
  // A bus answers each SYNC a little later: cycle (zero) until a fresh reading of every
  // drive, on the period's schedule (a bus: every cycle writes, SYNC and heartbeat go on).
  for (int k = 0;; ++k) {
    now_ns = 0;
    if (monotonic)  // the schedule's time, as the loop's; missed periods skipped, no burst
      clock.sleep_until_ns(now_ns = hal::skip_missed_periods(last_write_ns + period, clock.now_ns(), period));
    if (!hw->read(now_ns)) fail(now_ns, "run: hardware: " + hw->fault().text());
    bool fresh = true;
    for (int j = 0; j < nd; ++j) fresh = fresh && hw->drive(j).valid;
    if (fresh && !monotonic) break;
    if (!fresh && k == 50) fail(now_ns, "run: the hardware gave no valid drive positions in 50 periods");
    stop_if_requested(now_ns, "waiting for fresh drive readings");
    hw->write(now_ns, zero);
    last_write_ns = now_ns;
    if (fresh) break;
    if (!monotonic) clock.sleep_ns(period);
  }
  if constexpr (Task::has_differential_drive) {
    const auto wp = world_pose_from_cart_coordinates(q_start[Task::drive_x], q_start[Task::drive_y],
                                                     q_start[Task::drive_psi]);
    if (!hw->set_cart_pose(wp[0], wp[1], wp[2], now_ns))
      throw std::runtime_error("run: the hardware has no valid wheel positions for the cart's odometry");
  }
}

/// Right before the loop's first cycle (run_realtime): its time on CLOCK_MONOTONIC, one
/// period after the start phase's last write; 0 (one period from now) without a bus. If
/// the set-up after that write (the kernel's start) took longer than a period, one more
/// zero cycle goes out now, so that the bus never falls silent for more than a period
/// plus the kernel's start.
template <class Task>
std::int64_t LoopCore<Task>::hand_over() {
  if (!monotonic) return 0;
  const std::int64_t period = static_cast<std::int64_t>(std::llround(1e9 / s.rate));
  if (const std::int64_t now = clock.now_ns(); now >= last_write_ns + period) {
    std::fill(drive_cmd.begin(), drive_cmd.end(), 0.0);
    const bool ok = hw->read(now);
    hw->write(now, drive_cmd);  // zero, or quick stop after a fault
    last_write_ns = now;
    if (!ok) throw std::runtime_error("run: hardware: " + hw->fault().text());
  }
  result.hardware.loop_start_ns = last_write_ns + period;
  return last_write_ns + period;
}

/// After the last cycle (not real-time): the drives stopped (safe_stop: for a bus quick
/// stop, disable voltage, heartbeat consumers off and the configured NMT state, after a
/// fault too), the last readings kept.
template <class Task>
void LoopCore<Task>::stop_hardware() {
  for (int i = 0; i < hw->drive_count(); ++i)
    result.hardware.drive_positions.push_back(hw->drive(i).position);
  // A requested quick stop puts the hardware in error on purpose: that is no fault.
  const bool asked = stopping == Stopping::quick && hw->fault().text().rfind("stop requested", 0) == 0;
  if (hw->fault().active && !asked) result.hardware.fault = hw->fault().text();
  result.hardware.stop_sequence_ok = hw->safe_stop();
}

template <class Task>
void LoopCore<Task>::stop_if_requested(std::int64_t now, const char* where) {
  if (!stop_requested_now()) return;
  if (hw && (hw->state() == hal::LifecycleState::active || hw->state() == hal::LifecycleState::error)) {
    hw->request_stop();  // this write is the quick stop
    const std::vector<double> zero(static_cast<size_t>(hw->drive_count()), 0.0);
    hw->write(now, zero);
    last_write_ns = now;
  }
  throw RunNotStarted(RunNotStarted::Reason::stop_requested,
                      "run: stopped by " + stop_by() + " during the bring-up (" + where + ")");
}

/// What the start move will do, one line per drive: from, to, how far, about how long at the
/// move's speed (its velocity limit, slowing down proportionally at the end), and a total.
template <class Task>
std::string LoopCore<Task>::start_move_plan(const std::vector<double>& target,
                                            const hal::MoveSettings& m) const {
  std::string plan = "the start move (every drive at once, to the task's start pose):\n";
  char b[256];
  double longest = 0, farthest = 0;
  int moving = 0;
  for (int i = 0; i < hw->drive_count(); ++i) {
    const auto k = static_cast<size_t>(i);
    const double from = hw->drive(i).position, to = target[k], d = std::abs(to - from), v = m.max_velocity[k];
    // Full speed down to v / gain of the way, then exponential to the tolerance.
    const double slow = v / m.gain;
    double secs = 0;
    if (d > m.tolerance && v > 0)
      secs = d > slow ? (d - slow) / v + std::log(slow / m.tolerance) / m.gain
                      : std::log(d / m.tolerance) / m.gain;
    const std::string label =
        k < drive_labels.size() && !drive_labels[k].empty() ? drive_labels[k] : "drive " + std::to_string(i);
    if (d > m.tolerance) {
      ++moving;
      std::snprintf(b, sizeof b, "  %s: %.3f -> %.3f rad (%.3f rad, about %.1f s at %.2g rad/s)\n",
                    label.c_str(), from, to, d, secs, v);
    } else {
      std::snprintf(b, sizeof b, "  %s: stays at %.3f rad\n", label.c_str(), from);
    }
    plan += b;
    longest = std::max(longest, secs);
    farthest = std::max(farthest, d);
  }
  std::snprintf(b, sizeof b, "  total: %d of %d drives move, the farthest %.3f rad, about %.1f s\n", moving,
                hw->drive_count(), farthest, longest);
  return plan + b;
}

template <class Task>
bool LoopCore<Task>::confirm_start_move(const std::string& plan, std::int64_t period) {
  // The question may take minutes (an operator at a terminal): it runs on a thread of its own
  // while this one keeps the bus cycling (zero; SYNC and heartbeat go on, the drives stay
  // enabled and watched). Not joined if the bring-up ends meanwhile (a stop request).
  auto answer = std::make_shared<std::atomic<int>>(-1);
  std::thread([answer, ask = s.confirm_start_move, plan] {
    bool yes = false;
    try {
      yes = ask(plan);
    } catch (...) {
    }
    answer->store(yes ? 1 : 0, std::memory_order_release);
  }).detach();
  const std::vector<double> zero(static_cast<size_t>(hw->drive_count()), 0.0);
  while (answer->load(std::memory_order_acquire) < 0) {
    std::int64_t now = 0;
    if (monotonic)
      clock.sleep_until_ns(now = hal::skip_missed_periods(last_write_ns + period, clock.now_ns(), period));
    else
      clock.sleep_ns(period), now = clock.now_ns();
    if (!hw->read(now)) {
      hw->write(now, zero);
      throw std::runtime_error("run: hardware: " + hw->fault().text());
    }
    stop_if_requested(now, "waiting for the start move's confirmation");
    hw->write(now, zero);
    last_write_ns = now;
  }
  return answer->load(std::memory_order_acquire) == 1;
}

}  // namespace tasc::loop
