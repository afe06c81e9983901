// The loop's one job here: the kernel's settings for a run, made in one place from what
// the run asks for (KernelDefaults): gains (2 /s unless named), velocity and acceleration
// limits (joints 1 rad/s, 10 rad/s^2; wheels 5 rad/s, 20 rad/s^2; or per actuator), the estimated chi_u and
// the estimator's prior (0.02) and measurement std (in units of each measurement's
// tolerance), the nominal period and the longest stall. Used by ClosedLoop (`tasc run`,
// Python's tasc.run) and by the C / Python kernels (tasc::embed).
#pragma once

#include <tasc/names.hpp>
#include <tasc/task_kernel.hpp>

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace tasc::loop {

struct KernelDefaults {
  double gain = 2.0;                    // K_p of every output, 1/s
  std::map<std::string, double> gains;  // K_p by output name, replacing `gain`
  double max_joint_velocity = 1.0, max_joint_acceleration = 10.0;
  double max_wheel_velocity = 5.0, max_wheel_acceleration = 20.0;
  /// Per actuator (size na, or empty): a value > 0 replaces its kind's limit above; 0 keeps it.
  std::vector<double> actuator_velocity, actuator_acceleration;
  std::vector<int> estimated;           // chi_u indices (names::uncertainty_subset); empty: no estimator
  double estimator_initial_std = 0.02;  // prior: a few cm / degrees of calibration error
  double measurement_std = 0.1;         // the estimator's, in units of each measurement's tolerance
  double period = 1e-3;                 // s, the loop's nominal period
  double max_period_ratio = 10;         // a step longer than this many periods is a fault
};

/// The names of the task's actuators, in the kernel's order: the joints by their robot
/// coordinate ("arm.q3"), then a cart's wheels "wheel.left", "wheel.right".
template <class Task>
std::vector<std::string> actuator_names() {
  std::vector<std::string> n;
  for (int j = 0; j < Task::nq; ++j)
    if (!TaskController<Task>::is_cart_coordinate(j))
      n.emplace_back(Task::info().robot[static_cast<size_t>(j)].name);
  if constexpr (Task::has_differential_drive) {
    n.emplace_back("wheel.left");
    n.emplace_back("wheel.right");
  }
  return n;
}

/// The index of actuator `name` in actuator_names(); throws std::invalid_argument "task 'rosta'
/// has no actuator named 'x' (known: arm.q1, ...)".
template <class Task>
int actuator_index(const std::string& name) {
  const std::vector<std::string> n = actuator_names<Task>();
  for (size_t j = 0; j < n.size(); ++j)
    if (n[j] == name) return static_cast<int>(j);
  std::string known;
  for (const auto& k : n) known += (known.empty() ? "" : ", ") + k;
  throw std::invalid_argument(names::no_such(Task::info().name, "actuator", name) + " (known: " + known +
                              ")");
}

/// The kernel settings of `d`; throws std::invalid_argument ("kernel: ...") on a value out
/// of range and names::no_such() for an unknown output name.
template <class Task>
typename TaskKernel<Task>::Settings kernel_settings(const KernelDefaults& d) {
  const auto& info = Task::info();
  typename TaskKernel<Task>::Settings ks;
  if (!(d.gain >= 0) || !std::isfinite(d.gain)) throw std::invalid_argument("kernel: the gain must be >= 0");
  ks.gain.setConstant(d.gain);
  for (const auto& [name, kp] : d.gains) {
    const int i = names::index_of(info.outputs, name);
    if (i < 0) throw std::invalid_argument(names::no_such(info.name, "output", name));
    ks.gain[i] = kp;
  }
  for (double v :
       {d.max_joint_velocity, d.max_joint_acceleration, d.max_wheel_velocity, d.max_wheel_acceleration})
    if (!(v > 0) || !std::isfinite(v))
      throw std::invalid_argument("kernel: velocity and acceleration limits must be > 0");
  for (const auto* per : {&d.actuator_velocity, &d.actuator_acceleration}) {
    if (!per->empty() && per->size() != static_cast<size_t>(Task::na))
      throw std::invalid_argument("kernel: " + std::to_string(per->size()) + " per-actuator limits for " +
                                  std::to_string(Task::na) + " actuators");
    for (double v : *per)
      if (!(v >= 0) || !std::isfinite(v))
        throw std::invalid_argument("kernel: a per-actuator limit must be > 0 (or 0: its kind's)");
  }
  for (int j = 0; j < Task::na; ++j) {
    const bool wheel = Task::has_differential_drive && j >= Task::na - 2;
    const auto j_ = static_cast<size_t>(j);
    ks.max_velocity[j] = wheel ? d.max_wheel_velocity : d.max_joint_velocity;
    ks.max_acceleration[j] = wheel ? d.max_wheel_acceleration : d.max_joint_acceleration;
    if (!d.actuator_velocity.empty() && d.actuator_velocity[j_] > 0)
      ks.max_velocity[j] = d.actuator_velocity[j_];
    if (!d.actuator_acceleration.empty() && d.actuator_acceleration[j_] > 0)
      ks.max_acceleration[j] = d.actuator_acceleration[j_];
  }
  ks.estimate = !d.estimated.empty();
  ks.estimated_count = static_cast<int>(d.estimated.size());
  for (size_t k = 0; k < d.estimated.size(); ++k) ks.estimated[k] = d.estimated[k];
  if (!(d.estimator_initial_std > 0) || !(d.measurement_std > 0))
    throw std::invalid_argument("kernel: estimator standard deviations must be > 0");
  ks.estimator.initial_std = d.estimator_initial_std;
  if (!(d.period > 0) || !(d.period <= 1))
    throw std::invalid_argument("kernel: the period must be in (0, 1] s, got " + std::to_string(d.period));
  ks.nominal_period = d.period;
  ks.max_period_ratio = d.max_period_ratio;
  for (int i = 0; i < Task::nz; ++i)
    ks.estimator.measurement_std[i] = d.measurement_std * info.measurements[static_cast<size_t>(i)].tolerance;
  return ks;
}

}  // namespace tasc::loop
