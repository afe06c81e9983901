// CompiledDynamicTask<Task>: dynamic_task.hpp for one generated Task struct. Included by
// the generated registry (bindings/c/CMakeLists.txt) once per compiled task.
#pragma once

#include <tasc/hal/sim_backend.hpp>
#include <tasc/loop/kernel_defaults.hpp>
#include <tasc/names.hpp>
#include <tasc/sim/world.hpp>
#include <tasc/sim/world_source.hpp>
#include <tasc/task_kernel.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include "dynamic_task.hpp"

namespace tasc::embed {

/// chi_u indices named by `names` (names::uncertainty_subset), sorted; a coordinate named
/// twice is an error.
template <class Task>
std::vector<int> estimated_indices(const std::vector<std::string>& names) {
  std::vector<int> subset = names::uncertainty_subset(Task::info(), names, "estimate");
  std::sort(subset.begin(), subset.end());
  if (std::adjacent_find(subset.begin(), subset.end()) != subset.end())
    throw std::invalid_argument("estimate names an uncertainty coordinate twice");
  return subset;
}

template <class Task>
class CompiledKernelInstance final : public KernelInstance {
 public:
  using Kernel = TaskKernel<Task>;
  static constexpr int nq = Task::nq, nf = Task::nf, nu = Task::nu, ny = Task::ny, nz = Task::nz,
                       np = Task::np, kNa = Task::na;

  CompiledKernelInstance(const TaskModel& model, const KernelOptions& o) : model_(model) {
    loop::KernelDefaults d;
    d.gain = o.gain;
    d.max_joint_velocity = o.max_joint_velocity;
    d.max_joint_acceleration = o.max_joint_acceleration;
    d.max_wheel_velocity = o.max_wheel_velocity;
    d.max_wheel_acceleration = o.max_wheel_acceleration;
    subset_ = estimated_indices<Task>(o.estimate);
    d.estimated = subset_;
    d.estimator_initial_std = o.estimator_initial_std;
    d.measurement_std = o.measurement_std;
    d.period = o.period;
    const typename Kernel::Settings ks = loop::kernel_settings<Task>(d);
    kernel_ = std::make_unique<Kernel>(ks);
    in_.q.setZero();
    in_.z.setZero();
  }

  const TaskModel& model() const override { return model_; }
  int na() const override { return kNa; }
  std::span<const int> estimated() const override { return subset_; }
  int output_measurement(int i) const override { return Task::output_measurement[static_cast<size_t>(i)]; }

  bool start(const double* q, const double* y_ref) override {
    const typename Task::VectorQ qv = Eigen::Map<const typename Task::VectorQ>(q);
    typename Task::VectorF f = model_.nominal_feature();
    Task::features_direct(kernel_->parameters(), qv, Kernel::nominal_uncertainty(), f);
    const typename Task::VectorY y = Eigen::Map<const typename Task::VectorY>(y_ref);
    const bool ok = kernel_->start(qv, f, y);
    kernel_->references().set_target(y);
    return ok;
  }

  CycleOutcome step_aged(const double* q, const double* z, const unsigned char* valid, const double* age,
                         const unsigned char* fresh, double dt, double* command) noexcept override {
    in_.q = Eigen::Map<const typename Task::VectorQ>(q);
    in_.z = Eigen::Map<const typename Task::VectorZ>(z);
    for (int i = 0; i < nz; ++i) {
      const auto k = static_cast<size_t>(i);
      in_.valid[k] = valid[i] != 0;
      in_.age[k] = age ? age[i] : 0.0;
      in_.fresh[k] = fresh ? fresh[i] != 0 : true;
    }
    const auto r = kernel_->step(in_, dt, cmd_);
    Eigen::Map<typename Kernel::VectorA>{command} = cmd_;
    CycleOutcome out;
    out.faults = r.faults;
    out.latched = r.latched;
    out.resolution_iterations = r.resolution.iterations;
    out.resolution_residual = r.resolution.residual;
    out.estimator_used = r.estimator.used;
    out.active_outputs = r.active_outputs;
    out.sigma_min = r.solve.sigma_min;
    out.damping = r.solve.damping;
    out.stale = r.stale;
    return out;
  }

  void set_reference(const double* y) noexcept override {
    kernel_->references().set_target(Eigen::Map<const typename Task::VectorY>(y));
  }
  void set_gain(int i, double kp) noexcept override { kernel_->set_gain(i, kp); }
  void set_output_weight(int i, double w) noexcept override { kernel_->set_output_weight(i, w); }
  void set_actuator_weight(int j, double w) noexcept override { kernel_->set_actuator_weight(j, w); }
  void set_parameter(int k, double v) noexcept override { kernel_->set_parameter(k, v); }
  void reset_faults() noexcept override { kernel_->reset_faults(); }

  void feature_estimate(double* f) const noexcept override {
    Eigen::Map<typename Task::VectorF>{f} = kernel_->feature_estimate();
  }
  void uncertainty_estimate(double* u) const noexcept override {
    Eigen::Map<typename Task::VectorU>{u} = kernel_->uncertainty_estimate();
  }
  void model_outputs(double* y) const noexcept override {
    Eigen::Map<typename Task::VectorY>{y} = kernel_->model_outputs();
  }
  void desired_rates(double* y) const noexcept override {
    Eigen::Map<typename Task::VectorY>{y} = kernel_->desired_rates();
  }
  void reference(double* y) const noexcept override {
    Eigen::Map<typename Task::VectorY>{y} = kernel_->references().position();
  }
  void parameters(double* P) const noexcept override {
    if constexpr (np > 0) Eigen::Map<typename Task::VectorP>{P} = kernel_->parameters();
  }
  std::uint32_t latched_faults() const noexcept override { return kernel_->latched_faults(); }

 private:
  const TaskModel& model_;
  std::vector<int> subset_;
  std::unique_ptr<Kernel> kernel_;
  typename Kernel::Inputs in_;
  typename Kernel::VectorA cmd_ = Kernel::VectorA::Zero();
};

template <class Task>
class CompiledSimulatedCell final : public SimulatedCell {
 public:
  static constexpr int nq = Task::nq, nu = Task::nu, ny = Task::ny, nz = Task::nz, kNa = Task::na;
  using VectorQ = typename Task::VectorQ;
  using VectorU = typename Task::VectorU;
  using VectorZ = typename Task::VectorZ;

  /// The cell's world: the one simulated world (as `tasc run`'s, without named offsets,
  /// teach values, start offset, blackouts or sensor timing), errors beginning "cell: ".
  static sim::WorldSettings world_settings(const CellOptions& o) {
    sim::WorldSettings w;
    w.disturbance = o.disturbance;
    w.seed = o.seed;
    w.noise = o.noise;
    w.context = "cell";
    return w;
  }

  CompiledSimulatedCell(const TaskModel& model, const CellOptions& o)
      : model_(model), world_(world_settings(o)), backend_(robot_config()) {
    u_true_ = world_.true_uncertainty();
    targets_ = world_.targets();
    free_ = world_.free();
    const VectorQ q_start = world_.start();
    // The hardware start of `tasc run` (ClosedLoop::World::start_hardware) on the sim
    // backend: the joints put at the start, the wheels at 0, the odometry at the start pose.
    if (!backend_.configure() || !backend_.activate() || !backend_.read(now_ns_))
      throw std::runtime_error("cell: the sim backend did not start: " + backend_.fault().text());
    drive_cmd_.fill(0.0);
    for (size_t k = 0; k < free_.size(); ++k) drive_cmd_[k] = q_start[free_[k]];
    if (!backend_.set_initial_positions(
            std::span<const double>(drive_cmd_.data(), static_cast<size_t>(backend_.drive_count()))) ||
        !backend_.read(now_ns_))
      throw std::runtime_error("cell: the sim backend refused the start pose: " + backend_.fault().text());
    drive_cmd_.fill(0.0);
    if constexpr (Task::has_differential_drive) {
      const auto wp = world_pose_from_cart_coordinates(q_start[Task::drive_x], q_start[Task::drive_y],
                                                       q_start[Task::drive_psi]);
      if (!backend_.set_cart_pose(wp[0], wp[1], wp[2], now_ns_))
        throw std::runtime_error("cell: the sim backend has no wheel positions for the odometry");
    }
  }

  const TaskModel& model() const override { return model_; }
  int na() const override { return kNa; }

  bool read(double* q, double* z, unsigned char* valid) noexcept override {
    if (!backend_.read(now_ns_)) return false;
    const VectorQ qv = sim::chi_q_from_hardware<Task>(backend_, free_);
    VectorZ zv;
    std::array<bool, nz> ok{};
    if (!world_.measure_now(qv, zv, ok)) return false;
    Eigen::Map<VectorQ>{q} = qv;
    Eigen::Map<VectorZ>{z} = zv;
    for (int i = 0; i < nz; ++i) valid[i] = ok[static_cast<size_t>(i)] ? 1 : 0;
    return true;
  }

  bool write_and_advance(const double* command, double dt) noexcept override {
    if (!(dt > 0) || !std::isfinite(dt)) return false;
    for (int j = 0; j < kNa; ++j) drive_cmd_[static_cast<size_t>(j)] = command[j];
    const bool ok =
        backend_.write(now_ns_, std::span<const double>(drive_cmd_.data(), static_cast<size_t>(kNa)));
    now_ns_ += static_cast<std::int64_t>(std::llround(dt * 1e9));
    return backend_.read(now_ns_) && ok;
  }

  void targets(double* y) const noexcept override { Eigen::Map<typename Task::VectorY>{y} = targets_; }
  void true_uncertainty(double* u) const noexcept override { Eigen::Map<VectorU>{u} = u_true_; }
  double time() const noexcept override { return static_cast<double>(now_ns_) * 1e-9; }

 private:
  static hal::SimulatedRobotConfig robot_config() {
    hal::SimulatedRobotConfig rc;
    rc.joints = 0;
    for (int j = 0; j < nq; ++j)
      if (!TaskController<Task>::is_cart_coordinate(j)) ++rc.joints;
    rc.cart = Task::has_differential_drive;
    const typename Task::VectorP P = Task::default_parameters();
    rc.wheel_radius = Task::wheel_radius(P);
    rc.track = Task::track(P);
    return rc;
  }

  const TaskModel& model_;
  sim::SimulatedWorld<Task> world_;
  VectorU u_true_;
  typename Task::VectorY targets_;
  std::vector<int> free_;
  hal::SimBackend backend_;
  std::array<double, hal::kMaxDrives> drive_cmd_{};
  std::int64_t now_ns_ = 0;
};

template <class Task>
class CompiledDynamicTask final : public DynamicTask {
 public:
  const TaskModel& model() const override { return model_; }
  int na() const override { return Task::na; }

  ResolutionResult resolve(const Eigen::VectorXd& P, const Eigen::VectorXd& q, const Eigen::VectorXd& u,
                           Eigen::VectorXd& f) const override {
    check(P, Task::np, "the tunable-parameter vector");
    check(q, Task::nq, "chi_q");
    check(u, Task::nu, "chi_u");
    check(f, Task::nf, "chi_f (the initial guess)");
    FeatureResolver<Task> resolver;
    typename Task::VectorF ff = f;
    const ResolutionResult r = resolver.resolve(P, q, u, ff);
    f = ff;
    return r;
  }

  ControllerSolution solve(const Eigen::VectorXd& P, const Eigen::VectorXd& q, const Eigen::VectorXd& f,
                           const Eigen::VectorXd& u, const Eigen::VectorXd& rhs, const Eigen::VectorXd& wy,
                           const Eigen::VectorXd& wa) const override {
    check(P, Task::np, "the tunable-parameter vector");
    check(q, Task::nq, "chi_q");
    check(f, Task::nf, "chi_f");
    check(u, Task::nu, "chi_u");
    check(rhs, Task::ny, "the desired output rates");
    check(wy, Task::ny, "the output weights");
    check(wa, Task::na, "the actuator weights");
    for (Eigen::Index j = 0; j < wa.size(); ++j)
      if (!(wa[j] > 0)) throw std::invalid_argument("actuator weight " + std::to_string(j) + " must be > 0");
    const typename Task::VectorP Pf = P;
    const typename Task::VectorQ qf = q;
    const typename Task::VectorF ff = f;
    const typename Task::VectorU uf = u;
    typename Task::VectorL l;
    typename Task::LoopJacobians J;
    typename Task::OutputJacobians F;
    typename Task::VectorY y;
    Task::loop_jacobians(Pf, qf, ff, uf, l, J);
    Task::output_jacobians(Pf, qf, ff, y, F);
    auto controller = std::make_unique<TaskController<Task>>();
    if (!controller->factor_loops(J))
      throw std::runtime_error("a loop Jacobian L_f block is singular at this point");
    controller->linearize(F);
    controller->update_actuation(Pf, qf);
    typename TaskController<Task>::VectorA qa;
    ControllerSolution s;
    s.info = controller->solve(rhs, wy, wa, qa);
    s.A = controller->A();
    s.B = controller->B();
    s.S = controller->S();
    s.qa_dot = qa;
    return s;
  }

  std::unique_ptr<KernelInstance> make_kernel(const KernelOptions& o) const override {
    return std::make_unique<CompiledKernelInstance<Task>>(model_, o);
  }
  std::unique_ptr<SimulatedCell> make_cell(const CellOptions& o) const override {
    return std::make_unique<CompiledSimulatedCell<Task>>(model_, o);
  }

 private:
  void check(const Eigen::VectorXd& v, int n, const char* what) const {
    if (v.size() != n)
      throw std::invalid_argument(std::string(what) + " has " + std::to_string(v.size()) +
                                  " entries; task '" + model_.name() + "' has " + std::to_string(n));
  }
  CompiledTaskModel<Task> model_;
};

}  // namespace tasc::embed
