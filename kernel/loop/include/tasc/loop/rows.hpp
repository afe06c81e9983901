// The loop's one job here: the time series and the summary. The columns (t, per output
// y / y_ref / valid, chi_q, commands, estimated chi_u, faults, stale), one row per logged
// cycle, and at the end each output's final error, convergence and time to converge, the
// estimate against the truth, each measurement's health, and why commanded references did
// not converge.
#pragma once

#include <tasc/loop/core.hpp>
#include <tasc/loop/stop.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace tasc::loop {

template <class Task>
void LoopCore<Task>::column_names(RunResult& r, const std::vector<int>& subset) {
  const auto& info = Task::info();
  r.columns.push_back("t");
  for (const auto& o : info.outputs) {
    r.columns.push_back(o.name);
    r.columns.push_back(std::string(o.name) + ".ref");
    r.columns.push_back(std::string(o.name) + ".valid");
  }
  for (const auto& c : info.robot) r.columns.push_back(std::string("q.") + c.name);
  for (int j = 0; j < na; ++j) r.columns.push_back("cmd." + std::to_string(j));
  for (int k : subset)
    r.columns.push_back(std::string("uhat.") + info.uncertainty[static_cast<size_t>(k)].name);
  r.columns.push_back("faults");
  r.columns.push_back("stale");  // valid measurements the kernel did not use (too old)
}

/// One time-series row at time t into `out` (columns values).
template <class Task>
void LoopCore<Task>::row(double t, Values& out) const {
  int c = 0;
  out[c++] = t;
  for (int i = 0; i < ny; ++i) {
    const int m = Task::output_measurement[static_cast<size_t>(i)];
    const bool valid = m >= 0 && in.valid[static_cast<size_t>(m)];
    out[c++] = m >= 0 ? in.z[m] : kernel->model_outputs()[i];
    out[c++] = kernel->references().position()[i];
    out[c++] = valid ? 1.0 : 0.0;
  }
  for (int i = 0; i < nq; ++i) out[c++] = q[i];
  for (int j = 0; j < na; ++j) out[c++] = cmd[j];
  for (int k : subset) out[c++] = kernel->uncertainty_estimate()[k];
  out[c++] = static_cast<double>(last_faults);
  out[c++] = static_cast<double>(last_stale);
}

template <class Task>
void LoopCore<Task>::finish() {
  const auto& info = Task::info();
  result.seconds = s.seconds;
  result.converged = result.faults == 0;
  for (int i = 0; i < ny; ++i) {
    OutputSummary o;
    o.name = info.outputs[static_cast<size_t>(i)].name;
    o.unit = info.outputs[static_cast<size_t>(i)].unit;
    o.tolerance = info.outputs[static_cast<size_t>(i)].tolerance;
    o.reference = targets[i];
    const int m = Task::output_measurement[static_cast<size_t>(i)];
    o.final = m >= 0 ? in.z[m] : kernel->model_outputs()[i];
    o.error = o.final - o.reference;
    const bool valid = m < 0 || in.valid[static_cast<size_t>(m)];
    o.converged = valid && std::abs(o.error) <= o.tolerance;
    o.time_to_converge = o.converged ? last_outside[static_cast<size_t>(i)] : -1;
    result.converged = result.converged && o.converged;
    result.outputs.push_back(o);
  }
  for (int k : subset) {
    result.estimated.push_back(info.uncertainty[static_cast<size_t>(k)].name);
    result.estimate_final.push_back(kernel->uncertainty_estimate()[k]);
    result.estimate_true.push_back(world->true_uncertainty()[k]);
  }
  result.measurements.assign(static_cast<size_t>(nz), {});
  for (int i = 0; i < nz; ++i) {
    MeasurementHealth& h = result.measurements[static_cast<size_t>(i)];
    h.name = info.measurements[static_cast<size_t>(i)].name;
    h.source = measurement_source[static_cast<size_t>(i)];
    health[static_cast<size_t>(i)].summarize(h);
  }
  explain_commanded_references();
  if (result.stop.requested) result.seconds = result.stop.ended;  // the loop's last cycle
  stop_note();
}

/// Why a run whose references were changed by command did not converge: for each output
/// that missed, whether the targets conflict — the weighted least-squares step from the
/// final state toward every reference (the kernel's A S and weights, undamped unless
/// singular) still leaves it outside tolerance — or it was still on its way.
template <class Task>
void LoopCore<Task>::explain_commanded_references() {
  if (result.converged || result.faults) return;
  const auto& info = Task::info();
  char b[160];
  std::string changed;
  for (int i = 0; i < ny; ++i) {
    const auto k = static_cast<size_t>(i);
    if (reference_commanded_at[k] < 0) continue;
    std::snprintf(b, sizeof b, "%s%s %.6g -> %.6g at t %.2f s", changed.empty() ? "" : ", ",
                  info.outputs[k].name, reference_before[i], targets[i], reference_commanded_at[k]);
    changed += b;
  }
  if (changed.empty()) return;
  TaskController<Task> c = kernel->controller();
  VectorY e = VectorY::Zero(), w = VectorY::Zero();
  for (int i = 0; i < ny; ++i) {
    const auto& o = result.outputs[static_cast<size_t>(i)];
    const int m = Task::output_measurement[static_cast<size_t>(i)];
    const bool seen = m < 0 || in.valid[static_cast<size_t>(m)];
    if (!seen || !(kernel->settings().output_weight[i] > 0)) continue;
    e[i] = o.reference - o.final;
    w[i] = kernel->settings().output_weight[i];
  }
  VectorA dq = VectorA::Zero();
  c.solve(e, w, kernel->settings().actuator_weight, dq);
  const VectorY left = e - c.A() * c.S() * dq;
  std::string conflicting, on_way, conflict_left, on_way_left;
  for (int i = 0; i < ny; ++i) {
    const auto& o = result.outputs[static_cast<size_t>(i)];
    if (o.converged) continue;
    const bool conflict = w[i] > 0 && std::abs(left[i]) > o.tolerance;
    std::string& names = conflict ? conflicting : on_way;
    std::string& rest = conflict ? conflict_left : on_way_left;
    std::snprintf(b, sizeof b, "%s%s %.3g (tolerance %.3g)", rest.empty() ? "" : ", ", o.name.c_str(),
                  std::abs(left[i]), o.tolerance);
    rest += b;
    names += (names.empty() ? "" : ", ") + o.name;
  }
  std::string note = "references changed by command: " + changed;
  if (!conflicting.empty())
    note += "; " + conflicting +
            " did not converge: the targets now conflict (coupled to the commanded references, their "
            "targets were taught for the previous ones): the least-squares step from the final state toward "
            "all references still leaves " +
            conflict_left + "; command their references too, or lower their weights";
  if (!on_way.empty())
    note += "; " + on_way + " did not converge yet: still on their way (the least-squares step from the " +
            "final state leaves " + on_way_left + "): a longer run would converge";
  result.notes.push_back(note);
}

}  // namespace tasc::loop
