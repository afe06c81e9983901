// The loop's one job here (with commands.hpp: telemetry and command application): the
// model check of a tunable-parameter command, asked by the DDS bridge before the command
// reaches the loop.
#pragma once

#include <tasc/feature_resolver.hpp>
#include <tasc/loop/telemetry.hpp>
#include <tasc/task_controller.hpp>
#include <tasc/task_kernel.hpp>

#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

namespace tasc::loop {

/// The compiled task's model asked about a change of tunable parameters before it reaches
/// the loop (CommandModelCheck; the telemetry's thread, not real-time): from the latest
/// chi_q, chi_f estimate and chi_u estimate, with the candidate parameters, chi_f must
/// resolve (the kernel's FeatureResolver and settings, warm-started as the next cycle would
/// be), every L_f block must be regular, and the model outputs, the controller's
/// linearization and the actuator command of a solve must be finite: the checks whose
/// failure makes TaskKernel::step fault (and the fault latches for the rest of the run).
template <class Task>
class ParameterModelCheck final : public CommandModelCheck {
 public:
  using Kernel = TaskKernel<Task>;
  using VectorP = typename Task::VectorP;
  using VectorQ = typename Task::VectorQ;
  using VectorF = typename Task::VectorF;
  using VectorU = typename Task::VectorU;
  using VectorY = typename Task::VectorY;
  using VectorA = typename Kernel::VectorA;

  /// `subset`: the estimated chi_u coordinates, in LoopState::u_hat order; `index`: each
  /// tunable parameter's index into P, in LoopLayout::parameters order.
  ParameterModelCheck(const typename Kernel::Settings& ks, std::vector<int> subset, std::vector<int> index)
      : ks_(ks), subset_(std::move(subset)), index_(std::move(index)) {}

  /// The state the kernel started from, for the checks before the first published state
  /// (the telemetry, and with it this check, starts before the hardware and the kernel do).
  void set_start(const VectorQ& q, const VectorF& f, const VectorU& u) {
    std::lock_guard<std::mutex> lock(mutex_);
    q_start_ = q;
    f_start_ = f;
    u_start_ = u;
    started_ = true;
  }

  std::string check(const std::vector<double>& values, const LoopState* latest) override {
    std::lock_guard<std::mutex> lock(mutex_);  // the bridge's thread against set_start()
    if (!started_ && !latest) return "the loop has not started yet";
    if (values.size() != index_.size())
      return "the model check got " + std::to_string(values.size()) + " parameter values for " +
             std::to_string(index_.size());
    VectorP P = Task::default_parameters();
    for (size_t k = 0; k < index_.size(); ++k) P[index_[k]] = values[k];
    VectorQ q = q_start_;
    VectorF f = f_start_;
    VectorU u = u_start_;
    VectorY y_d = VectorY::Zero(), y = VectorY::Zero();
    if (latest && latest->nq == Task::nq && latest->nf == Task::nf && latest->ny == Task::ny &&
        latest->ne == static_cast<int>(subset_.size())) {
      for (int i = 0; i < Task::nq; ++i) q[i] = latest->q[static_cast<size_t>(i)];
      for (int i = 0; i < Task::nf; ++i) f[i] = latest->f_hat[static_cast<size_t>(i)];
      for (size_t k = 0; k < subset_.size(); ++k) u[subset_[k]] = latest->u_hat[k];
      for (int i = 0; i < Task::ny; ++i)
        y[i] = latest->y[static_cast<size_t>(i)], y_d[i] = latest->y_d[static_cast<size_t>(i)];
    }
    if (!std::isfinite(q.sum()) || !std::isfinite(f.sum()) || !std::isfinite(u.sum()))
      return "the latest state is not finite (the loop has faulted)";
    FeatureResolver<Task> resolver(ks_.resolution);
    const ResolutionResult r = resolver.resolve(P, q, u, f);
    if (!r.converged)
      return "the loops no longer resolve (feature resolution: residual " + number(r.residual) + " after " +
             std::to_string(r.iterations) + " iterations, tolerance " + number(ks_.resolution.tolerance) +
             ")";
    Task::loop_jacobians(P, q, f, u, l_, J_);
    if (!controller_.factor_loops(J_)) return "a loop Jacobian L_f becomes singular";
    Task::output_jacobians(P, q, f, y_model_, F_);
    if (!std::isfinite(y_model_.sum())) return "the model outputs are not finite";
    controller_.linearize(F_);
    controller_.update_actuation(P, q);
    if (!std::isfinite(controller_.A().sum()) || !std::isfinite(controller_.B().sum()))
      return "the controller's linearization is not finite";
    for (int i = 0; i < Task::ny; ++i) {
      const int m = Task::output_measurement[static_cast<size_t>(i)];
      const double yi = latest && m >= 0 ? y[i] : y_model_[i];
      rhs_[i] = ks_.gain[i] * (y_d[i] - yi);
    }
    if (!latest) rhs_.setZero();
    VectorA cmd = VectorA::Zero();
    controller_.solve(rhs_, ks_.output_weight, ks_.actuator_weight, cmd);
    if (!std::isfinite(cmd.sum())) return "the actuator command is not finite";
    return "";
  }

 private:
  static std::string number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
  }
  typename Kernel::Settings ks_;
  std::vector<int> subset_, index_;
  std::mutex mutex_;
  bool started_ = false;
  VectorQ q_start_ = VectorQ::Zero();
  VectorF f_start_ = VectorF::Zero();
  VectorU u_start_ = VectorU::Zero();
  TaskController<Task> controller_{ks_.controller};
  typename Task::VectorL l_;
  typename Task::LoopJacobians J_;
  typename Task::OutputJacobians F_;
  VectorY y_model_, rhs_;
};

}  // namespace tasc::loop
