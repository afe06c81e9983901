// The loop's one job here: the phases of one cycle, the same for a simulation and a bus.
//   read     RobotHardware::read(now) (a simulation integrates the time since the last
//            cycle; every measurement source is sampled: CANopen sensor nodes, DDS inputs, the
//            simulated world), then chi_q from the drives (bound by name) and the cart pose,
//            and z from the bound measurements with their ages and whether each is a new
//            sample; a measurement that is a robot coordinate and bound to no sensor reads chi_q;
//            each measurement's health (valid, age, the intervals it was invalid: health.hpp)
//   control  TaskKernel::step (resolve chi_f, estimate, control), convergence bookkeeping,
//            the measurements the kernel left unused (stale)
//   write    the stop requests (stop.hpp), then RobotHardware::write(now, commands) (zero after
//            a runner fault or unless running; during a stop the ramp to zero or quick stop)
// Real-time: no allocation, lock or blocking.
#pragma once

#include <tasc/loop/core.hpp>
#include <tasc/loop/stop.hpp>
#include <tasc/sim/world_source.hpp>

#include <algorithm>
#include <cmath>

namespace tasc::loop {

/// The hardware takes in its feedback up to `now` (a simulation integrates its last
/// command up to it), then drives and sensors are read at time t. False if the
/// hardware read failed (hw_ok) or the true features cannot be computed.
template <class Task>
bool LoopCore<Task>::read(double t, std::int64_t now) {
  t_now = t;
  now_ns = now;
  hw_ok = hw->read(now);
  q = sim::chi_q_from_hardware<Task>(*hw, world->free(), &drive_of);
  for (const auto& w : world_sources)
    if (!w->last_ok()) return false;  // the true features cannot be computed
  for (int i = 0; i < nz; ++i) {
    const auto k = static_cast<size_t>(i);
    if (channel[k] < 0) {  // a robot coordinate bound to no sensor: chi_q
      in.z[i] = q[Task::measurement_robot_coordinate[k]];
      in.valid[k] = true, in.age[k] = 0, in.fresh[k] = true;
      health[k].record(t, true, 0);
      continue;
    }
    const hal::MeasurementReading r = hw->measurement(channel[k]);
    in.valid[k] = r.valid;
    in.z[i] = r.valid ? r.value : 0.0;
    // A stamp within the hardware's tolerance ahead of now (clock granularity) is age 0.
    in.age[k] =
        r.valid ? std::max<double>(0.0, static_cast<double>(hw->measurement_age_ns(channel[k])) * 1e-9) : 0.0;
    in.fresh[k] = r.stamp_ns != last_stamp[k];
    last_stamp[k] = r.stamp_ns;
    health[k].record(t, in.valid[k], in.age[k]);
  }
  in.q = q;
  return hw_ok;
}

template <class Task>
void LoopCore<Task>::control(double t, double step_dt) {
  const auto report = kernel->step(in, step_dt, cmd);
  result.faults |= report.faults;
  last_faults = report.faults;
  last_stale = report.stale;
  for (int i = 0; i < nz; ++i)
    if (report.stale_measurements[static_cast<size_t>(i)]) health[static_cast<size_t>(i)].stale();
  result.max_loop_residual = std::max(result.max_loop_residual, report.resolution.residual);
  if (!world_sources.empty()) {  // the truth is known only when the world measures
    Task::loop_constraints(P, q, world->true_features(), world->true_uncertainty(), l);
    result.max_true_loop_residual = std::max(result.max_true_loop_residual, l.cwiseAbs().maxCoeff());
  }
  const auto& info = Task::info();
  for (int i = 0; i < ny; ++i) {
    const int m = Task::output_measurement[static_cast<size_t>(i)];
    const bool inside = m >= 0 && in.valid[static_cast<size_t>(m)] &&
                        std::abs(in.z[m] - targets[i]) <= info.outputs[static_cast<size_t>(i)].tolerance;
    if (!inside) last_outside[static_cast<size_t>(i)] = t;
    if (inside) ever_inside[static_cast<size_t>(i)] = true;
  }
}

/// Zero unless running (a fault, mode hold); during a stop the ramp to zero or quick stop
/// (the stop requests are read here, at the cycle boundary: stop.hpp). False if the hardware
/// refused the command (it is in error: zero / quick stop went out), except after a requested
/// quick stop, which puts it in error on purpose.
template <class Task>
bool LoopCore<Task>::write(bool zero) {
  poll_stop();
  if (zero || mode != LoopMode::run) cmd.setZero();
  stop_command(zero);
  last_cmd = cmd;
  for (int j = 0; j < na; ++j) drive_cmd[static_cast<size_t>(drive_of[static_cast<size_t>(j)])] = cmd[j];
  return hw->write(now_ns, drive_cmd) || stopping == Stopping::quick;
}

}  // namespace tasc::loop
