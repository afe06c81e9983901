// The loop's one job here: telemetry packing and command application. A validated command
// applied whole at the cycle boundary (apply(), real-time), the layout the telemetry
// announces (loop_layout(), with the parameter model check), and one logged record packed
// into a LoopState for the telemetry (publish(), the logging thread).
#pragma once

#include <tasc/loop/core.hpp>
#include <tasc/loop/stop.hpp>

#include <limits>
#include <memory>
#include <string>

namespace tasc::loop {

/// A validated command, whole, at the cycle boundary of time t (real-time: no allocation).
template <class Task>
void LoopCore<Task>::apply(const LoopCommand& c, double t) {
  for (int k = 0; k < c.count && k < kMaxCommandChanges; ++k) {
    const LoopChange& ch = c.changes[static_cast<size_t>(k)];
    switch (ch.kind) {
      case LoopChange::reference:
        if (reference_commanded_at[static_cast<size_t>(ch.index)] < 0)
          reference_before[ch.index] = targets[ch.index];
        reference_commanded_at[static_cast<size_t>(ch.index)] = t;
        targets[ch.index] = ch.value;
        kernel->references().set_target(ch.index, ch.value);
        break;
      case LoopChange::reference_rate:
        target_rates[ch.index] = ch.value;
        kernel->references().set_limits(target_rates,
                                        VectorY::Constant(std::numeric_limits<double>::infinity()));
        break;
      case LoopChange::gain: kernel->set_gain(ch.index, ch.value); break;
      case LoopChange::weight: kernel->set_output_weight(ch.index, ch.value); break;
      case LoopChange::parameter: kernel->set_parameter(ch.index, ch.value); break;
    }
  }
  if (c.mode != 0 && stopping == Stopping::no) mode = static_cast<LoopMode>(c.mode);
  if (mode == LoopMode::stop && stopping == Stopping::no) {  // the controlled stop of a request (stop.hpp)
    stop_by_command = true;
    begin_stop(s.stop.quick_stop);
  }
}

template <class Task>
LoopLayout LoopCore<Task>::loop_layout() const {
  const auto& info = Task::info();
  LoopLayout l;
  l.task = info.name;
  l.rate = s.rate;
  for (const auto& o : info.outputs) {
    l.outputs.emplace_back(o.name);
    l.units.emplace_back(o.unit);
    l.tolerances.push_back(o.tolerance);
  }
  for (const auto& c : info.robot) l.robot.emplace_back(c.name);
  for (const auto& c : info.feature) l.features.emplace_back(c.name);
  for (int k : subset) l.estimated.emplace_back(info.uncertainty[static_cast<size_t>(k)].name);
  for (int j = 0; j < na; ++j) l.actuators.push_back("cmd." + std::to_string(j));
  for (int i = 0; i < ny; ++i) {
    l.targets.push_back(targets[i]);
    l.target_rates.push_back(target_rates[i]);
    l.gains.push_back(kernel->settings().gain[i]);
    l.weights.push_back(kernel->settings().output_weight[i]);
  }
  for (const auto& p : info.parameters)
    if (p.tunable) {
      l.parameters.emplace_back(p.name);
      l.parameter_index.push_back(p.index);
      l.parameter_values.push_back(kernel->parameters()[p.index]);
      l.parameter_min.push_back(p.min);
      l.parameter_max.push_back(p.max);
      l.parameter_default.push_back(p.value);
    }
  for (int i = 0; i < nz; ++i) l.measurements.emplace_back(info.measurements[static_cast<size_t>(i)].name);
  l.measurement_sources = measurement_source;
  model_check = std::make_shared<ParameterModelCheck<Task>>(kernel->settings(), subset, l.parameter_index);
  if (started) model_check->set_start(q, kernel->feature_estimate(), kernel->uncertainty_estimate());
  l.model_check = model_check;
  return l;
}

/// One record to the telemetry (the logging thread). (Mode stop ends the run through the
/// cycle: apply(), stop.hpp.)
template <class Task, class Runner>
void publish(LoopTelemetry& tel, Runner& runner, const LoopCore<Task>& w, const realtime::CycleTiming& t,
             const typename LoopCore<Task>::Row& r, LoopState& s) {
  constexpr int nq = Task::nq, na = Task::na, ny = Task::ny, nu = Task::nu, nz = Task::nz;
  constexpr int kMaxColumns = LoopCore<Task>::kMaxColumns;
  s.timing = t;
  s.mode = r.mode;
  s.nq = nq, s.na = na, s.ny = ny, s.nf = Task::nf, s.ne = static_cast<int>(w.subset.size()), s.nz = nz;
  int c = 0;
  s.t = r.values[c++];
  for (int i = 0; i < ny; ++i) {
    s.y[i] = r.values[c++];
    s.y_d[i] = r.values[c++];
    s.valid[i] = r.values[c++] != 0;
  }
  for (int i = 0; i < nq; ++i) s.q[i] = r.values[c++];
  for (int j = 0; j < na; ++j) s.command[j] = r.values[c++];
  for (int k = 0; k < s.ne; ++k) s.u_hat[k] = r.values[c++];
  s.kernel_faults = static_cast<std::uint32_t>(r.values[c++]);
  s.stale = static_cast<int>(r.values[c++]);
  for (int i = 0; i < Task::nf; ++i) s.f_hat[i] = r.f_hat[i];
  for (int i = 0; i < nz; ++i) {
    const auto k = static_cast<size_t>(i);
    s.z[k] = r.z[i], s.z_valid[k] = r.z_valid[k], s.z_age[k] = r.z_age[k];
  }
  s.overruns = runner.overruns();
  s.missed_periods = runner.missed_periods();
  s.ring_dropped = runner.ring().dropped();
  tel.state(s);
  static_assert(kMaxColumns > 0 && nq <= kMaxTelemetrySize && na <= kMaxTelemetrySize &&
                    ny <= kMaxTelemetrySize && Task::nf <= kMaxTelemetrySize && nu <= kMaxTelemetrySize &&
                    nz <= kMaxTelemetrySize,
                "the task is too large for LoopState (kMaxTelemetrySize)");
}

}  // namespace tasc::loop
