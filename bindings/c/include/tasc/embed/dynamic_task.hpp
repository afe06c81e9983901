// A compiled task behind a run-time interface for the faces that choose a task by name
// (the Python module and the C API): the task model (task_model.hpp) plus chi_f
// resolution, the controller's A, B and one solve, a kernel to step cycle by cycle, and
// the simulated cell (the simulated robot behind hal::SimBackend plus the task's
// simulated sensors) that the C example and Python drive.
//
// Set-up calls (make_kernel, make_cell, the analysis functions) allocate. KernelInstance
// step() and the setters do not: the kernel and its buffers are sized at creation.
#pragma once

#include <tasc/feature_resolver.hpp>
#include <tasc/task_controller.hpp>
#include <tasc/task_model.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace tasc::embed {

/// Settings of a kernel created by name (the same defaults as `tasc run`).
struct KernelOptions {
  double gain = 2.0;  // K_p of every output, 1/s
  double max_joint_velocity = 1.0, max_joint_acceleration = 10.0;
  double max_wheel_velocity = 5.0, max_wheel_acceleration = 20.0;
  /// Estimated chi_u: group or coordinate names; "default" the first group; "none" or empty: none.
  std::vector<std::string> estimate{"default"};
  double estimator_initial_std = 0.02;
  /// Measurement standard deviation of the estimator, in units of each measurement's tolerance.
  double measurement_std = 0.1;
  /// The loop's nominal period, s: a step with dt above 10 periods (or <= 0) is a fault.
  double period = 1e-3;
};

/// What one cycle reports (no allocation).
struct CycleOutcome {
  std::uint32_t faults = 0;   // raised in this cycle (KernelFault bits)
  std::uint32_t latched = 0;  // since the last reset; commands are zero while non-zero
  int resolution_iterations = 0;
  double resolution_residual = 0;
  int estimator_used = 0;
  int active_outputs = 0;
  double sigma_min = 0, damping = 0;
  int stale = 0;  // valid measurements not used: older than the kernel's max measurement age or its history
};

/// One controller solve at a point (eq. in task_controller.hpp).
struct ControllerSolution {
  Eigen::MatrixXd A, B, S;  // ny x nq, ny x nu, nq x na
  Eigen::VectorXd qa_dot;   // na
  ControllerSolveInfo info;
};

class KernelInstance {
 public:
  virtual ~KernelInstance() = default;
  virtual const TaskModel& model() const = 0;
  virtual int na() const = 0;
  virtual std::span<const int> estimated() const = 0;
  /// Index into z of the measurement of output `i`, -1 if none.
  virtual int output_measurement(int i) const = 0;

  /// Resolves chi_f at chi_q (from the directly computed features at nominal chi_u) and
  /// sets the references (start and target) to y_ref. False: chi_f did not resolve.
  virtual bool start(const double* q, const double* y_ref) = 0;
  /// One cycle; q (nq), z (nz), valid (nz, non-zero = valid), command (na) out. Every reading
  /// captured now and new.
  CycleOutcome step(const double* q, const double* z, const unsigned char* valid, double dt,
                    double* command) noexcept {
    return step_aged(q, z, valid, nullptr, nullptr, dt, command);
  }
  /// One cycle with each reading's age (nz, s, finite and >= 0: checked by the caller; nullptr:
  /// all 0) and whether it is a new sample (nz, non-zero = new; nullptr: all new). A valid
  /// reading older than the kernel's max measurement age (0.2 s) or its history is not used
  /// (CycleOutcome::stale); an aged one is compensated for the robot's motion since
  /// (docs/kernel.md).
  virtual CycleOutcome step_aged(const double* q, const double* z, const unsigned char* valid,
                                 const double* age, const unsigned char* fresh, double dt,
                                 double* command) noexcept = 0;

  virtual void set_reference(const double* y_target) noexcept = 0;
  virtual void set_gain(int output, double kp) noexcept = 0;
  virtual void set_output_weight(int output, double w) noexcept = 0;
  virtual void set_actuator_weight(int actuator, double w) noexcept = 0;
  virtual void set_parameter(int index, double value) noexcept = 0;
  virtual void reset_faults() noexcept = 0;

  // State, copied into caller buffers of the documented sizes.
  virtual void feature_estimate(double* f) const noexcept = 0;      // nf
  virtual void uncertainty_estimate(double* u) const noexcept = 0;  // nu
  virtual void model_outputs(double* y) const noexcept = 0;         // ny
  virtual void desired_rates(double* ydot) const noexcept = 0;      // ny
  virtual void reference(double* y_d) const noexcept = 0;           // ny
  virtual void parameters(double* P) const noexcept = 0;            // np
  virtual std::uint32_t latched_faults() const noexcept = 0;
};

/// Settings of the simulated cell (the same meaning as in loop::RunSettings).
struct CellOptions {
  double disturbance = 0.005;
  std::uint64_t seed = 1;
  double noise = 0;  // in units of each measurement's tolerance
};

/// The simulated process: hal::SimBackend (ideal velocity drives, differential-drive cart)
/// and the task's sensors computed in a true world with disturbed chi_u; references taught
/// there, the robot started away from them (as `tasc run`).
class SimulatedCell {
 public:
  virtual ~SimulatedCell() = default;
  virtual const TaskModel& model() const = 0;
  virtual int na() const = 0;
  /// Drives and sensors at the current simulated time. False: true features not computable.
  virtual bool read(double* q, double* z, unsigned char* valid) noexcept = 0;
  /// Velocity commands (na) applied over the next `dt` seconds of simulated time.
  virtual bool write_and_advance(const double* command, double dt) noexcept = 0;
  virtual void targets(double* y_ref) const noexcept = 0;       // ny, the taught references
  virtual void true_uncertainty(double* u) const noexcept = 0;  // nu
  virtual double time() const noexcept = 0;
};

/// The run-time face of one compiled task.
class DynamicTask {
 public:
  virtual ~DynamicTask() = default;
  virtual const TaskModel& model() const = 0;
  virtual int na() const = 0;
  /// chi_f with l(chi_q, chi_f, chi_u) = 0 by Newton from `f` (in place).
  virtual ResolutionResult resolve(const Eigen::VectorXd& P, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& u, Eigen::VectorXd& f) const = 0;
  /// A, B and S at (chi_q, chi_f, chi_u) and the solve of (A S) qa' = rhs with the weights.
  virtual ControllerSolution solve(const Eigen::VectorXd& P, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& f, const Eigen::VectorXd& u,
                                   const Eigen::VectorXd& rhs, const Eigen::VectorXd& output_weight,
                                   const Eigen::VectorXd& actuator_weight) const = 0;
  virtual std::unique_ptr<KernelInstance> make_kernel(const KernelOptions& o) const = 0;
  virtual std::unique_ptr<SimulatedCell> make_cell(const CellOptions& o) const = 0;
};

/// Every compiled task (generated from the tasc_add_task() calls).
std::span<const DynamicTask* const> dynamic_tasks();
/// The task named `name`; throws std::invalid_argument listing the compiled ones.
const DynamicTask& find_dynamic_task(const std::string& name);

}  // namespace tasc::embed
