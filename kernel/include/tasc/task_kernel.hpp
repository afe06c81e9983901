// One control cycle of the constraint-based task (the seed's Fig. 6), on a compiled task:
//
//   inputs chi_q (drives, cart pose) and z (sensors, each with validity, age and whether it
//   is a new sample), the period dt
//   -> input guard (a period outside its range, non-finite or implausible values, a
//      non-finite or negative age: fault)
//   -> chi_f resolution from the loop constraints (Newton, block diagonal L_f)
//   -> reduced-order estimator update of the chi_u subset from the new samples, then chi_f
//      re-resolved
//   -> Jacobians at (chi_q, chi_f_hat, chi_u_hat), A and B of the task controller
//   -> reference generator, ydot° = ydot_d + K_p (y_d - z), constraints of sensors that
//      cannot see (or whose reading is too old) switched off
//   -> weighted damped least squares for the actuated velocities (eq. (15) for the cart)
//   -> velocity / acceleration limits, NaN guard -> actuator commands.
//
// Everything is sized by the compiled task and allocated at construction: step() does
// not allocate, lock or block (tests/test_kernel_no_allocation.cpp). Faults latch: after
// one, every command is zero until reset_faults(). A cycle that faults changes no state:
// chi_f_hat, chi_u_hat and the estimator's covariance are committed only at the end of a
// cycle without a fault, so reset_faults() always gives back a kernel that works.
//
// Measurement ages (docs/kernel.md): a reading captured `age` s before the cycle (a camera
// image) is used as z_m + [z_model(now) - z_model(t_c)] - H_u (chi_u_hat(now) - chi_u_hat(t_c)),
// t_c = now - age, with z_model(t_c) and chi_u_hat(t_c) from a fixed-size history of the
// kernel's own model: only the robot's motion since the capture is added (a Smith
// predictor). The estimator uses a reading only in the cycle it is new (`fresh`). A reading
// older than max_measurement_age or than the history is not used that cycle (its
// constraints drop out as with an occlusion); that is not a fault.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>

#include "command_limiter.hpp"
#include "feature_resolver.hpp"
#include "model_history.hpp"
#include "reduced_order_estimator.hpp"
#include "reference_generator.hpp"
#include "task_controller.hpp"

namespace tasc {

/// Fault bits reported by a cycle.
enum KernelFault : std::uint32_t {
  kFaultNone = 0,
  kFaultNonFiniteInput = 1u << 0,          // NaN/Inf in chi_q or in a valid measurement or its age
  kFaultImplausibleMeasurement = 1u << 1,  // |z_i| above its plausibility limit, or a negative age
  kFaultResolution = 1u << 2,              // chi_f did not converge
  kFaultSingularLoop = 1u << 3,            // an L_f block is singular
  kFaultNonFiniteCommand = 1u << 4,        // the solve produced NaN/Inf
  kFaultPeriod = 1u << 5,                  // dt <= 0, non-finite or above max_period_ratio x nominal
  kFaultImplausibleRobotState = 1u << 6,   // a chi_q entry outside its range (with margin)
};

/// Human-readable names of the fault bits set in `faults`, e.g. "resolution|non-finite input".
inline const char* fault_name(std::uint32_t bit) {
  switch (bit) {
    case kFaultNonFiniteInput: return "non-finite input";
    case kFaultImplausibleMeasurement: return "implausible measurement";
    case kFaultResolution: return "feature resolution did not converge";
    case kFaultSingularLoop: return "singular loop Jacobian";
    case kFaultNonFiniteCommand: return "non-finite command";
    case kFaultPeriod: return "period out of range";
    case kFaultImplausibleRobotState: return "implausible robot coordinates";
    default: return "unknown";
  }
}

namespace detail {
template <std::size_t N>
constexpr std::array<bool, N> all_true() {
  std::array<bool, N> a{};
  a.fill(true);
  return a;
}
}  // namespace detail

template <class Task>
class TaskKernel {
 public:
  static constexpr int nq = Task::nq, nf = Task::nf, nu = Task::nu, ny = Task::ny, nz = Task::nz,
                       na = Task::na;
  using VectorP = typename Task::VectorP;
  using VectorQ = typename Task::VectorQ;
  using VectorF = typename Task::VectorF;
  using VectorU = typename Task::VectorU;
  using VectorY = typename Task::VectorY;
  using VectorZ = typename Task::VectorZ;
  using VectorA = Eigen::Matrix<double, na, 1>;

  struct Settings {
    VectorY gain = VectorY::Constant(1.0);           // K_p, 1/s
    VectorY output_weight = VectorY::Constant(1.0);  // W_y; 0 switches a constraint off
    VectorA actuator_weight = VectorA::Constant(1.0);
    VectorA max_velocity = VectorA::Constant(1.0);       // rad/s (joints, wheels)
    VectorA max_acceleration = VectorA::Constant(10.0);  // rad/s^2
    VectorZ measurement_limit = VectorZ::Constant(1e6);  // |z_i| above this is implausible
    /// chi_q outside [q_min, q_max] is implausible: the task's coordinate ranges (joint
    /// limits), widened by `range_margin` of their span on each side.
    VectorQ q_min = robot_range(true), q_max = robot_range(false);
    double nominal_period = 1e-3;  // s, the loop's period
    double max_period_ratio = 10;  // a dt above this many nominal periods is a fault
    /// reset_faults() re-initialises the estimator when an estimated chi_u entry is this
    /// many prior standard deviations away from where it started (or not finite).
    double estimate_reset_sigma = 20;
    ResolutionSettings resolution;
    typename TaskController<Task>::Settings controller;
    bool estimate = false;
    std::array<int, nu> estimated{};  // chi_u indices, the first `estimated_count` used
    int estimated_count = 0;
    typename ReducedOrderEstimator<Task>::Settings estimator;
    /// A valid measurement older than this (s) is not used in the cycle (its constraints
    /// drop out as with an occlusion); not a fault.
    double max_measurement_age = 0.2;
    /// Cycles of the model history for measurements with an age (allocated at
    /// construction). A valid measurement older than the history reaches is not used in the
    /// cycle either. At 1 kHz, 256 cycles reach back 256 ms.
    int history_length = 256;
  };

  struct Inputs {
    VectorQ q;
    VectorZ z;
    std::array<bool, nz> valid{};
    /// s, >= 0: how old each reading is at this cycle's time (captured at the cycle's time
    /// minus its age). 0: captured now (and no history is kept while every age is 0).
    std::array<double, nz> age{};
    /// true: a new sample this cycle; false: the last sample, held between the frames of a
    /// slower sensor. The controller uses both, the estimator only new samples.
    std::array<bool, nz> fresh = detail::all_true<nz>();
  };

  struct CycleReport {
    std::uint32_t faults = 0;   // raised in this cycle
    std::uint32_t latched = 0;  // all faults since the last reset
    ResolutionResult resolution;
    EstimatorUpdateInfo estimator;
    ControllerSolveInfo solve;
    LimitInfo limits;
    int active_outputs = 0;
    int stale = 0;  // valid measurements not used: older than max_measurement_age or the history
    std::array<bool, nz> stale_measurements{};  // which ones `stale` counts
  };

  explicit TaskKernel(const Settings& s = {})
      : settings_(s), resolver_(s.resolution), controller_(s.controller), history_(s.history_length) {
    P_ = Task::default_parameters();
    u_hat_ = nominal_uncertainty();
    u_rate_.setZero();
    f_hat_.setZero();
    f_work_.setZero();
    f_start_.setZero();
    u_work_ = u_prior_ = u_hat_;
    limiter_.set_limits(s.max_velocity, s.max_acceleration);
    configure_estimator();
    y_model_.setZero();
    z_model_.setZero();
    z_now_.setZero();
    z_used_.setZero();
    z_scratch_.setZero();
    z_at_.setZero();
    u_at_.setZero();
    du_.setZero();
    d_.setZero();
  }

  // ----- set-up (not real-time) --------------------------------------------------------
  /// Resolves chi_f for the first time from `f_guess` (e.g. the nominal or directly
  /// computed features) and starts the references at `y_start`.
  /// The estimator starts afresh from its prior around the current chi_u estimate (the
  /// nominal one unless set_uncertainty_estimate() gave another). The model history starts
  /// empty.
  bool start(const VectorQ& q, const VectorF& f_guess, const VectorY& y_start) {
    if (!std::isfinite(u_hat_.sum())) u_hat_ = nominal_uncertainty();
    u_prior_ = u_hat_;
    estimator_.reset();
    f_work_ = f_guess;
    const bool ok = std::isfinite(f_guess.sum()) && resolver_.resolve(P_, q, u_hat_, f_work_).converged;
    if (ok) f_hat_ = f_start_ = f_work_;
    references_.reset(y_start);
    limiter_.reset();
    history_.clear();
    recording_ = false;
    return ok;
  }
  /// Clears the latched faults. A kernel whose estimate went astray (non-finite, or
  /// farther than estimate_reset_sigma prior deviations) gets its estimator re-initialised
  /// from the prior, and non-finite feature estimates go back to the start's.
  void reset_faults() {
    latched_ = 0;
    limiter_.reset();
    if (!estimate_plausible()) {
      u_hat_ = u_prior_;
      estimator_.reset();
    }
    if (!std::isfinite(f_hat_.sum())) f_hat_ = f_start_;
  }

  // ----- run-time changes, applied between cycles ---------------------------------------
  ReferenceGenerator<ny>& references() { return references_; }
  const ReferenceGenerator<ny>& references() const { return references_; }
  void set_gain(int output, double kp) { settings_.gain[output] = kp; }
  void set_output_weight(int output, double w) { settings_.output_weight[output] = w; }
  void set_actuator_weight(int actuator, double w) { settings_.actuator_weight[actuator] = w; }
  void set_parameter(int index, double value) { P_[index] = value; }
  void set_uncertainty_estimate(const VectorU& u) { u_hat_ = u; }
  /// Known motion of the uncertain geometry (e.g. a conveyor), for the -B chi_u' term.
  void set_uncertainty_rate(const VectorU& rate) { u_rate_ = rate; }
  const Settings& settings() const { return settings_; }
  const VectorP& parameters() const { return P_; }

  // ----- the cycle ----------------------------------------------------------------------
  CycleReport step(const Inputs& in, double dt, VectorA& command) {
    CycleReport r;
    r.faults = cycle(in, dt, command, r);
    if (r.faults) latched_ |= r.faults;
    if (latched_) {
      command.setZero();
      limiter_.reset();
    }
    r.latched = latched_;
    return r;
  }

  // ----- state ----------------------------------------------------------------------------
  const VectorF& feature_estimate() const { return f_hat_; }
  const VectorU& uncertainty_estimate() const { return u_hat_; }
  const VectorY& model_outputs() const { return y_model_; }
  const VectorY& desired_rates() const { return ydot_desired_; }
  const std::array<bool, ny>& output_active() const { return active_; }
  const TaskController<Task>& controller() const { return controller_; }
  const ReducedOrderEstimator<Task>& estimator() const { return estimator_; }
  std::uint32_t latched_faults() const { return latched_; }
  /// The kernel's time: the sum of the periods of the cycles that passed the period check.
  double time() const { return time_; }
  /// The model history (empty until a measurement with an age > 0 arrives after start()).
  const ModelHistory<nz, nu>& history() const { return history_; }

  /// The task's robot-coordinate ranges widened by `margin` of their span on each side.
  static VectorQ robot_range(bool lower, double margin = 0.1) {
    VectorQ r;
    const auto& info = Task::info().robot;
    for (int i = 0; i < nq; ++i) {
      const auto& c = info[static_cast<size_t>(i)];
      const double m = margin * (c.max - c.min);
      r[i] = lower ? c.min - m : c.max + m;
    }
    return r;
  }

  static VectorU nominal_uncertainty() {
    VectorU u;
    const auto& info = Task::info().uncertainty;
    for (int i = 0; i < nu; ++i) u[i] = info[static_cast<size_t>(i)].nominal;
    return u;
  }

 private:
  void configure_estimator() {
    const int n = settings_.estimate ? settings_.estimated_count : 0;
    estimator_.configure(std::span<const int>(settings_.estimated.data(), static_cast<size_t>(n)),
                         settings_.estimator);
  }

  /// The estimate is finite and no estimated entry is farther than estimate_reset_sigma
  /// prior standard deviations from where the estimator started.
  bool estimate_plausible() const {
    if (!std::isfinite(u_hat_.sum()) || !estimator_.healthy()) return false;
    const double bound = settings_.estimate_reset_sigma * estimator_.settings().initial_std;
    for (int k = 0; k < estimator_.size(); ++k) {
      const int i = estimator_.index(k);
      if (!(std::abs(u_hat_[i] - u_prior_[i]) <= bound)) return false;
    }
    return true;
  }

  /// The input guard: nothing of the cycle has run yet when it fails. `aged`: a valid
  /// measurement has an age > 0; `held`: a valid measurement is not a new sample.
  std::uint32_t guard(const Inputs& in, double dt, bool& aged, bool& held) const {
    if (!(dt > 0) || !std::isfinite(dt) || dt > settings_.max_period_ratio * settings_.nominal_period)
      return kFaultPeriod;
    for (int i = 0; i < nq; ++i) {
      if (!std::isfinite(in.q[i])) return kFaultNonFiniteInput;
      if (!(in.q[i] >= settings_.q_min[i] && in.q[i] <= settings_.q_max[i]))
        return kFaultImplausibleRobotState;
    }
    for (int i = 0; i < nz; ++i) {
      const auto k = static_cast<size_t>(i);
      if (!in.valid[k]) continue;
      if (!std::isfinite(in.z[i]) || !std::isfinite(in.age[k])) return kFaultNonFiniteInput;
      if (std::abs(in.z[i]) > settings_.measurement_limit[i] || in.age[k] < 0)
        return kFaultImplausibleMeasurement;
      if (in.age[k] > 0) aged = true;
      if (!in.fresh[k]) held = true;
    }
    return kFaultNone;
  }

  /// Which valid measurements with an age the cycle can use: not older than
  /// max_measurement_age and within the history's reach. Counts the others in `r.stale` and
  /// marks them in `r.stale_measurements`.
  void select_aged(const Inputs& in, CycleReport& r) {
    for (int i = 0; i < nz; ++i) {
      const auto k = static_cast<size_t>(i);
      const double age = in.age[k];
      usable_[k] =
          in.valid[k] &&
          (age == 0 || (age <= settings_.max_measurement_age && history_.reaches(time_ - age, time_)));
      if (in.valid[k] && !usable_[k]) ++r.stale, r.stale_measurements[k] = true;
    }
  }

  /// The delay-compensated value of measurement i (age > 0, usable): z_m + [z_model(now) -
  /// z_model(t_c)] - H_u (u_now - u(t_c)), with H_u = -H_f L_f^-1 L_u, i.e. the reading moved
  /// by the robot's own motion since its capture t_c = now - age, not by the change of the
  /// chi_u estimate. `now_z`, `now_u`: the model at the current state. The lookup is cached
  /// per age (a camera's features share one); invalidate with cached_age_ = -1 when `now`
  /// changes. H_f is this cycle's (h_ready_), else computed here, only if chi_u_hat moved.
  double compensated(const Inputs& in, int i, const VectorZ& now_z, const VectorU& now_u) {
    const double age = in.age[static_cast<size_t>(i)];
    if (age != cached_age_) {
      const typename ModelHistory<nz, nu>::Entry now{time_, now_z, now_u};
      history_.at(time_ - age, now, z_at_, u_at_);  // reaches: checked by select_aged()
      du_ = now_u - u_at_;
      moved_ = !du_.isZero(0);
      if (moved_) d_.noalias() = controller_.Lf_inv_Lu() * du_;
      cached_age_ = age;
    }
    double v = in.z[i] + (now_z[i] - z_at_[i]);
    if (moved_) {
      if (!h_ready_) {
        Task::measurement_jacobians(P_, in.q, f_work_, z_scratch_, H_);
        h_ready_ = true;
      }
      v += H_.df.row(i).dot(d_);
    }
    return v;
  }

  std::uint32_t cycle(const Inputs& in, double dt, VectorA& command, CycleReport& r) {
    command.setZero();
    // 1. Input guard. The kernel's time advances with every period that passes its check.
    bool aged = false, held = false;
    if (const std::uint32_t bad = guard(in, dt, aged, held)) {
      if (bad != kFaultPeriod) time_ += dt;
      return bad;
    }
    time_ += dt;
    // Measurements with an age: the history is kept from the first one on (until start()).
    if (aged) {
      recording_ = true;
      select_aged(in, r);
    }
    h_ready_ = false;
    // The cycle works on copies of chi_f_hat and chi_u_hat and on the estimator's pending
    // state; they are committed at the end of a cycle without a fault.
    estimator_.discard();
    f_work_ = f_hat_;
    u_work_ = u_hat_;
    // 2. chi_f from the loop constraints.
    r.resolution = resolver_.resolve(P_, in.q, u_work_, f_work_);
    if (!r.resolution.converged) return kFaultResolution;
    // 3. Estimator: update the chi_u subset through H_u = -H_f L_f^-1 L_u, then re-resolve
    //    chi_f so that l(chi_q, chi_f_hat, chi_u_hat) = 0 holds again.
    Task::loop_jacobians(P_, in.q, f_work_, u_work_, l_, J_);
    if (!controller_.factor_loops(J_)) return kFaultSingularLoop;
    if (estimator_.size() > 0) {
      estimator_.predict(dt);
      Task::measurement_jacobians(P_, in.q, f_work_, z_model_, H_);
      h_ready_ = true;
      if (!aged && !held) {
        r.estimator = estimator_.update(in.z, in.valid, z_model_, H_.df, controller_.Lf_inv_Lu(), u_work_);
      } else {
        // Only new samples, those with an age compensated to the current model state.
        cached_age_ = -1;
        for (int i = 0; i < nz; ++i) {
          const auto k = static_cast<size_t>(i);
          valid_used_[k] = in.valid[k] && in.fresh[k] && (!aged || usable_[k]);
          z_used_[i] = valid_used_[k] && in.age[k] > 0 ? compensated(in, i, z_model_, u_work_) : in.z[i];
        }
        r.estimator =
            estimator_.update(z_used_, valid_used_, z_model_, H_.df, controller_.Lf_inv_Lu(), u_work_);
      }
      if (r.estimator.used > 0) {
        r.resolution = resolver_.resolve(P_, in.q, u_work_, f_work_);
        if (!r.resolution.converged) return kFaultResolution;
        Task::loop_jacobians(P_, in.q, f_work_, u_work_, l_, J_);
        if (!controller_.factor_loops(J_)) return kFaultSingularLoop;
      }
    }
    // 4. The controller's linearization at (chi_q, chi_f_hat, chi_u_hat). With a history:
    //    the model measurements at that state (unchanged since step 3 if the estimator ran
    //    and used nothing).
    Task::output_jacobians(P_, in.q, f_work_, y_model_, F_);
    controller_.linearize(F_);
    if (recording_) {
      if (estimator_.size() > 0 && r.estimator.used == 0)
        z_now_ = z_model_;
      else
        Task::measurements(P_, in.q, f_work_, z_now_);
      cached_age_ = -1;
    }
    // 5. References and desired output rates; outputs without a usable measurement drop
    //    out; a measurement with an age is compensated for the robot's motion since.
    references_.advance(dt);
    const VectorY& yd = references_.position();
    for (int i = 0; i < ny; ++i) {
      const int m = Task::output_measurement[static_cast<size_t>(i)];
      const auto k = static_cast<size_t>(m < 0 ? 0 : m);
      const bool seen = m < 0 || (in.valid[k] && (!aged || usable_[k]));
      const double y = m < 0                           ? y_model_[i]
                       : seen && aged && in.age[k] > 0 ? compensated(in, m, z_now_, u_work_)
                                                       : in.z[m];
      active_[static_cast<size_t>(i)] = seen && settings_.output_weight[i] > 0;
      weight_[i] = active_[static_cast<size_t>(i)] ? settings_.output_weight[i] : 0.0;
      ydot_desired_[i] = seen ? references_.rate()[i] + settings_.gain[i] * (yd[i] - y) : 0.0;
      if (active_[static_cast<size_t>(i)]) ++r.active_outputs;
    }
    rhs_ = ydot_desired_;
    rhs_.noalias() -= controller_.B() * u_rate_;
    // 6. Solve for the actuated velocities.
    controller_.update_actuation(P_, in.q);
    r.solve = controller_.solve(rhs_, weight_, settings_.actuator_weight, command);
    if (!std::isfinite(command.sum())) {
      command.setZero();
      return kFaultNonFiniteCommand;
    }
    // 7. Limits and the last guard.
    r.limits = limiter_.apply(command, dt);
    if (!r.limits.finite) return kFaultNonFiniteCommand;
    // 8. Commit.
    f_hat_ = f_work_;
    u_hat_ = u_work_;
    estimator_.commit();
    if (recording_) history_.push(time_, z_now_, u_work_);
    return kFaultNone;
  }

  Settings settings_;
  VectorP P_;
  VectorF f_hat_, f_work_, f_start_;
  VectorU u_hat_, u_work_, u_prior_, u_rate_;
  FeatureResolver<Task> resolver_;
  TaskController<Task> controller_;
  ReducedOrderEstimator<Task> estimator_;
  ReferenceGenerator<ny> references_;
  CommandLimiter<na> limiter_;
  typename Task::VectorL l_;
  typename Task::LoopJacobians J_;
  typename Task::OutputJacobians F_;
  typename Task::MeasurementJacobians H_;
  VectorY y_model_, ydot_desired_, weight_, rhs_;
  VectorZ z_model_;
  std::array<bool, ny> active_{};
  std::uint32_t latched_ = 0;
  // Measurement ages.
  ModelHistory<nz, nu> history_;
  double time_ = 0;
  bool recording_ = false;  // a measurement with an age arrived since start(): keep the history
  bool h_ready_ = false;    // H_ is this cycle's
  bool moved_ = false;      // chi_u_hat changed since the cached capture time
  double cached_age_ = -1;
  std::array<bool, nz> usable_{}, valid_used_{};
  VectorZ z_now_, z_used_, z_scratch_, z_at_;
  VectorU u_at_, du_;
  typename Task::VectorL d_;  // L_f^-1 L_u (u_now - u(t_c))
};

}  // namespace tasc
