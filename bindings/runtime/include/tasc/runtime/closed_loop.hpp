// ClosedLoop<Task>: the kernel of a compiled task on the simulated robot (see simulation.hpp).
#pragma once

#include <tasc/differential_drive.hpp>
#include <tasc/hal/simulated_robot.hpp>
#include <tasc/simulated_sensors.hpp>
#include <tasc/task_kernel.hpp>
#include <tasc/teaching.hpp>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "simulation.hpp"

namespace tasc::runtime {

template <class Task>
class ClosedLoop {
 public:
  using Kernel = TaskKernel<Task>;
  using VectorP = typename Task::VectorP;
  using VectorQ = typename Task::VectorQ;
  using VectorF = typename Task::VectorF;
  using VectorU = typename Task::VectorU;
  using VectorY = typename Task::VectorY;
  using VectorZ = typename Task::VectorZ;
  using VectorA = typename Kernel::VectorA;
  static constexpr int nq = Task::nq, nu = Task::nu, ny = Task::ny, nz = Task::nz, na = Task::na;

  explicit ClosedLoop(const RunSettings& s) : s_(s) {
    if (!(s.rate > 0) || !(s.seconds > 0) || !(s.log_rate > 0))
      throw std::invalid_argument("run: rate, seconds and log rate must be > 0");
    if (s.log_rate > s.rate) throw std::invalid_argument("run: log rate above the control rate");
  }

  RunResult run() {
    const auto& info = Task::info();
    RunResult result;
    result.task = info.name;
    const VectorP P = Task::default_parameters();
    const double dt = 1.0 / s_.rate;

    // The true world: nominal uncertainty plus small constant disturbances.
    std::mt19937_64 rng(s_.seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    VectorU u_nominal = Kernel::nominal_uncertainty(), u_true = u_nominal;
    for (int i = 0; i < nu; ++i) u_true[i] += s_.disturbance * unit(rng);
    for (const auto& [name, value] : s_.uncertainty) {
      int k = -1;
      for (int i = 0; i < nu; ++i)
        if (name == info.uncertainty[static_cast<size_t>(i)].name) k = i;
      if (k < 0) throw std::invalid_argument("run: no uncertainty coordinate named '" + name + "'");
      u_true[k] = u_nominal[k] + value;
    }

    // Teaching in the true world: the first loop's features at the desired pose.
    VectorQ q_nominal;
    for (int i = 0; i < nq; ++i) q_nominal[i] = info.robot[static_cast<size_t>(i)].nominal;
    Eigen::Matrix<double, 6, 1> teach_f = Eigen::Matrix<double, 6, 1>::Zero();
    const auto& g0 = info.feature_groups[0];
    std::map<std::string, double> teach_values = s_.teach;
    if (teach_values.empty()) teach_values[std::string(g0.name) + ".z"] = -0.005;
    for (const auto& [name, value] : teach_values) {
      int k = -1;
      for (int j = 0; j < 6; ++j)
        if (name == info.feature[static_cast<size_t>(g0.offset + j)].name) k = j;
      if (k < 0)
        throw std::invalid_argument("run: --teach names '" + name +
                                    "', which is not a coordinate of the taught loop '" + info.loops[0].name +
                                    "'");
      teach_f[k] = value;
    }
    std::vector<int> free;
    for (int j = 0; j < nq; ++j)
      if (!TaskController<Task>::is_cart_coordinate(j)) free.push_back(j);
    const TeachingResult<Task> taught = tasc::teach<Task>(P, q_nominal, u_true, 0, teach_f, free);
    if (!taught.ok)
      throw std::runtime_error("run: teaching failed (the desired pose is not reachable; residual " +
                               std::to_string(taught.residual) + ")");
    VectorY targets;
    for (int i = 0; i < ny; ++i) {
      const int m = Task::output_measurement[static_cast<size_t>(i)];
      targets[i] = m >= 0 ? taught.z[m] : 0.0;
    }

    // The start: away from the goal.
    VectorQ q_start = taught.q;
    if (!s_.start_offset.empty()) {
      if (static_cast<int>(s_.start_offset.size()) != nq)
        throw std::invalid_argument("run: the start offset needs " + std::to_string(nq) + " values");
      for (int i = 0; i < nq; ++i) q_start[i] += s_.start_offset[static_cast<size_t>(i)];
    } else {
      const double arm[6] = {0.06, -0.08, 0.1, 0.05, -0.08, 0.1};
      int a = 0;
      for (int i = 0; i < nq; ++i)
        if (!TaskController<Task>::is_cart_coordinate(i)) q_start[i] += arm[a++ % 6];
      if constexpr (Task::has_differential_drive) {
        q_start[Task::drive_x] += 0.15;
        q_start[Task::drive_y] += 0.1;
        q_start[Task::drive_psi] += 0.1;
      }
    }

    // The simulated robot.
    hal::SimulatedRobotConfig rc;
    rc.joints = static_cast<int>(free.size());
    rc.cart = Task::has_differential_drive;
    rc.wheel_radius = Task::wheel_radius(P);
    rc.track = Task::track(P);
    hal::SimulatedRobot robot(rc);
    for (size_t k = 0; k < free.size(); ++k) robot.set_joint_position(static_cast<int>(k), q_start[free[k]]);
    if constexpr (Task::has_differential_drive) {
      const auto w = world_pose_from_cart_coordinates(q_start[Task::drive_x], q_start[Task::drive_y],
                                                      q_start[Task::drive_psi]);
      robot.set_cart_pose(w[0], w[1], w[2]);
    }

    // Sensors.
    VectorZ noise_std = VectorZ::Zero();
    for (int i = 0; i < nz; ++i)
      noise_std[i] = s_.noise * info.measurements[static_cast<size_t>(i)].tolerance;
    SimulatedSensors<Task> sensors(P, u_true, noise_std, s_.seed + 1);
    std::vector<std::vector<bool>> blind(s_.blackouts.size(), std::vector<bool>(nz, false));
    for (size_t b = 0; b < s_.blackouts.size(); ++b)
      for (const auto& name : s_.blackouts[b].measurements) {
        bool any = false;
        for (int i = 0; i < nz; ++i) {
          const std::string m = info.measurements[static_cast<size_t>(i)].name;
          if (m == name || m.rfind(name + ".", 0) == 0) blind[b][static_cast<size_t>(i)] = any = true;
        }
        if (!any)
          throw std::invalid_argument("run: blackout names '" + name + "', which matches no measurement");
      }

    // The kernel.
    typename Kernel::Settings ks;
    ks.gain.setConstant(2.0);
    for (const auto& [name, kp] : s_.gains) ks.gain[output_index(name)] = kp;
    for (int j = 0; j < na; ++j) {
      const bool wheel = Task::has_differential_drive && j >= na - 2;
      ks.max_velocity[j] = wheel ? 5.0 : 1.0;
      ks.max_acceleration[j] = wheel ? 20.0 : 10.0;
    }
    const std::vector<int> subset = estimated_subset();
    ks.estimate = !subset.empty();
    ks.estimated_count = static_cast<int>(subset.size());
    for (size_t k = 0; k < subset.size(); ++k) ks.estimated[k] = subset[k];
    ks.estimator.initial_std = 0.02;  // prior: a few cm / degrees of calibration error
    for (int i = 0; i < nz; ++i)
      ks.estimator.measurement_std[i] =
          std::max(noise_std[i], 0.1 * info.measurements[static_cast<size_t>(i)].tolerance);
    Kernel kernel(ks);

    // Logging, preallocated.
    columns(result, subset);
    const int cycles = static_cast<int>(std::llround(s_.seconds * s_.rate));
    const int decimation = std::max(1, static_cast<int>(std::llround(s_.rate / s_.log_rate)));
    result.data.reserve(static_cast<size_t>(cycles / decimation + 2) * result.columns.size());
    std::vector<double> last_outside(ny, 0.0);
    std::vector<bool> ever_inside(ny, false);

    typename Kernel::Inputs in;
    VectorA cmd = VectorA::Zero();
    std::vector<double> drive_cmd(static_cast<size_t>(na), 0.0);
    VectorQ q = read_q(robot, free);
    if (!sensors.measure(q, in.z, in.valid))
      throw std::runtime_error("run: the true features cannot be computed");
    VectorF f_guess = sensors.true_features();
    // The kernel starts from what it can compute with its model (nominal chi_u).
    Task::features_direct(P, q, u_nominal, f_guess);
    // Constant references (the study's): the taught targets from the first cycle on.
    if (!kernel.start(q, f_guess, targets))
      throw std::runtime_error("run: the kernel cannot resolve chi_f at the start");
    kernel.references().set_target(targets);

    typename Task::VectorL l;
    for (int k = 0; k <= cycles; ++k) {
      const double t = k * dt;
      q = read_q(robot, free);
      if (!sensors.measure(q, in.z, in.valid))
        throw std::runtime_error("run: the true features cannot be computed");
      for (size_t b = 0; b < s_.blackouts.size(); ++b)
        if (t >= s_.blackouts[b].from && t < s_.blackouts[b].to)
          for (int i = 0; i < nz; ++i)
            if (blind[b][static_cast<size_t>(i)]) in.valid[static_cast<size_t>(i)] = false, in.z[i] = 0;
      in.q = q;
      const auto report = kernel.step(in, dt, cmd);
      result.faults |= report.faults;
      result.max_loop_residual = std::max(result.max_loop_residual, report.resolution.residual);
      Task::loop_constraints(P, q, sensors.true_features(), u_true, l);
      result.max_true_loop_residual = std::max(result.max_true_loop_residual, l.cwiseAbs().maxCoeff());
      for (int i = 0; i < ny; ++i) {
        const int m = Task::output_measurement[static_cast<size_t>(i)];
        const bool inside = m >= 0 && in.valid[static_cast<size_t>(m)] &&
                            std::abs(in.z[m] - targets[i]) <= info.outputs[static_cast<size_t>(i)].tolerance;
        if (!inside) last_outside[static_cast<size_t>(i)] = t;
        if (inside) ever_inside[static_cast<size_t>(i)] = true;
      }
      if (k % decimation == 0 || k == cycles) log_row(result, t, kernel, in, q, cmd, report.faults, subset);
      for (int j = 0; j < na; ++j) drive_cmd[static_cast<size_t>(j)] = cmd[j];
      robot.write(drive_cmd);
      robot.advance(dt);
    }
    result.cycles = cycles + 1;
    result.seconds = s_.seconds;

    // Summary.
    result.converged = result.faults == 0;
    for (int i = 0; i < ny; ++i) {
      OutputSummary o;
      o.name = info.outputs[static_cast<size_t>(i)].name;
      o.unit = info.outputs[static_cast<size_t>(i)].unit;
      o.tolerance = info.outputs[static_cast<size_t>(i)].tolerance;
      o.reference = targets[i];
      const int m = Task::output_measurement[static_cast<size_t>(i)];
      o.final = m >= 0 ? in.z[m] : kernel.model_outputs()[i];
      o.error = o.final - o.reference;
      const bool valid = m < 0 || in.valid[static_cast<size_t>(m)];
      o.converged = valid && std::abs(o.error) <= o.tolerance;
      o.time_to_converge = o.converged ? last_outside[static_cast<size_t>(i)] : -1;
      result.converged = result.converged && o.converged;
      result.outputs.push_back(o);
    }
    for (int k : subset) {
      result.estimated.push_back(info.uncertainty[static_cast<size_t>(k)].name);
      result.estimate_final.push_back(kernel.uncertainty_estimate()[k]);
      result.estimate_true.push_back(u_true[k]);
    }
    return result;
  }

 private:
  static int output_index(const std::string& name) {
    const auto& o = Task::info().outputs;
    for (size_t i = 0; i < o.size(); ++i)
      if (name == o[i].name) return static_cast<int>(i);
    throw std::invalid_argument("run: no output named '" + name + "'");
  }

  std::vector<int> estimated_subset() const {
    const auto& info = Task::info();
    std::vector<int> subset;
    for (const auto& e : s_.estimate) {
      if (e == "none") continue;
      std::string name =
          e == "default" ? std::string(info.uncertainty_groups.empty() ? "" : info.uncertainty_groups[0].name)
                         : e;
      if (name.empty()) continue;
      bool found = false;
      for (const auto& g : info.uncertainty_groups)
        if (name == g.name) {
          for (int j = 0; j < g.size; ++j) subset.push_back(g.offset + j);
          found = true;
        }
      for (size_t j = 0; j < info.uncertainty.size() && !found; ++j)
        if (name == info.uncertainty[j].name) {
          subset.push_back(static_cast<int>(j));
          found = true;
        }
      if (!found)
        throw std::invalid_argument("run: --estimate names '" + name +
                                    "', which is no uncertainty group or coordinate");
    }
    return subset;
  }

  static VectorQ read_q(const hal::SimulatedRobot& robot, const std::vector<int>& free) {
    VectorQ q = VectorQ::Zero();
    for (size_t k = 0; k < free.size(); ++k) q[free[k]] = robot.drive(static_cast<int>(k)).position;
    if constexpr (Task::has_differential_drive) {
      const auto c = robot.cart_pose();
      const auto r = cart_coordinates_from_world_pose(c.x, c.y, c.heading);
      q[Task::drive_x] = r[0];
      q[Task::drive_y] = r[1];
      q[Task::drive_psi] = r[2];
    }
    return q;
  }

  static void columns(RunResult& r, const std::vector<int>& subset) {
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
  }

  static void log_row(RunResult& r, double t, const Kernel& kernel, const typename Kernel::Inputs& in,
                      const VectorQ& q, const VectorA& cmd, std::uint32_t faults,
                      const std::vector<int>& subset) {
    r.data.push_back(t);
    for (int i = 0; i < ny; ++i) {
      const int m = Task::output_measurement[static_cast<size_t>(i)];
      const bool valid = m >= 0 && in.valid[static_cast<size_t>(m)];
      r.data.push_back(m >= 0 ? in.z[m] : kernel.model_outputs()[i]);
      r.data.push_back(kernel.references().position()[i]);
      r.data.push_back(valid ? 1.0 : 0.0);
    }
    for (int i = 0; i < nq; ++i) r.data.push_back(q[i]);
    for (int j = 0; j < na; ++j) r.data.push_back(cmd[j]);
    for (int k : subset) r.data.push_back(kernel.uncertainty_estimate()[k]);
    r.data.push_back(static_cast<double>(faults));
  }

  RunSettings s_;
};

}  // namespace tasc::runtime
