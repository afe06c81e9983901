// tasc's own control cycle with dynamic-size (heap) Eigen types: what the fixed sizes of
// TaskKernel buy. DynamicKernel<Task>::step is TaskKernel<Task>::step without the
// estimator (Settings::estimate = false, the default), line by line the same math:
//
//   input guard -> Newton on chi_f (feature_jacobians, one LU per 6x6 block, step
//   clipping) -> loop_jacobians, L_f^-1 L_q and L_f^-1 L_u by LU -> output_jacobians,
//   A = F_q - F_f L_f^-1 L_q, B = -F_f L_f^-1 L_u -> references, ydot° = ydot_d +
//   K_p (y_d - z) -> rhs = ydot° - B chi_u' -> S(chi_q) (eq. (15)) -> weighted damped
//   least squares through the eigen-decomposition of (A S)^T (A S) -> limits.
//
// Every vector and matrix the kernel itself computes with is Eigen::VectorXd /
// Eigen::MatrixXd (Newton step, the LU, L_f^-1 L_q, L_f^-1 L_u, A, B, S, the weighted
// system, its eigen-decomposition, the references, the limiter state), sized once in the
// constructor, as a careful user of dynamic sizes would. Only the generated task
// functions keep their fixed-size signatures (they exist only that way); their results
// are viewed as dynamic-size matrices through Eigen::Map, without copies. What is left
// is what dynamic sizes cost by themselves: no unrolling or vectorisation planned at
// compile time, run-time size checks and loops, and whatever temporaries Eigen puts on
// the heap (tasc-bench-kernel counts them).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <tasc/differential_drive.hpp>
#include <tasc/task_kernel.hpp>

namespace tasc::bench {

template <class Task>
class DynamicKernel {
 public:
  using Kernel = TaskKernel<Task>;
  static constexpr int nq = Task::nq, nf = Task::nf, nu = Task::nu, ny = Task::ny, nz = Task::nz,
                       na = Task::na, nl = Task::nl, nloops = Task::nloops;
  using MatrixX = Eigen::MatrixXd;
  using VectorX = Eigen::VectorXd;

  explicit DynamicKernel(const typename Kernel::Settings& s = {})
      : resolution_(s.resolution), controller_(s.controller) {
    P_ = Task::default_parameters();
    u_hat_ = Kernel::nominal_uncertainty();
    u_rate_ = VectorX::Zero(nu);
    f_hat_.setZero();
    gain_ = s.gain;
    output_weight_ = s.output_weight;
    actuator_weight_ = s.actuator_weight;
    max_velocity_ = s.max_velocity;
    max_acceleration_ = s.max_acceleration;
    measurement_limit_ = s.measurement_limit;
    last_ = VectorX::Zero(na);
    delta_ = VectorX::Zero(na);
    step_ = VectorX::Zero(6);
    lu_ = Eigen::PartialPivLU<MatrixX>(6);
    Xq_ = MatrixX::Zero(nl, nq);
    Xu_ = MatrixX::Zero(nl, nu);
    A_ = MatrixX::Zero(ny, nq);
    B_ = MatrixX::Zero(ny, nu);
    S_ = MatrixX::Zero(nq, na);
    Aa_ = MatrixX::Zero(ny, na);
    M_ = MatrixX::Zero(na, na);
    eig_ = Eigen::SelfAdjointEigenSolver<MatrixX>(na);
    bs_ = VectorX::Zero(ny);
    weight_ = VectorX::Zero(ny);
    ydot_ = VectorX::Zero(ny);
    rhs_ = VectorX::Zero(ny);
    inv_sqrt_wq_ = VectorX::Zero(na);
    atb_ = VectorX::Zero(na);
    coeff_ = VectorX::Zero(na);
    command_ = VectorX::Zero(na);
    yd_ = VectorX::Zero(ny);
    vd_ = VectorX::Zero(ny);
    target_ = VectorX::Zero(ny);
    max_rate_ = VectorX::Constant(ny, std::numeric_limits<double>::infinity());
    max_accel_ = VectorX::Constant(ny, std::numeric_limits<double>::infinity());
  }

  bool start(const typename Task::VectorQ& q, const typename Task::VectorF& f_guess,
             const typename Task::VectorY& y_start) {
    f_hat_ = f_guess;
    yd_ = y_start;
    vd_.setZero();
    last_.setZero();
    return resolve(q);
  }
  void set_target(const typename Task::VectorY& t) { target_ = t; }
  const typename Task::VectorF& feature_estimate() const { return f_hat_; }
  const MatrixX& A() const { return A_; }

  /// One cycle; returns the fault bits as TaskKernel::step does (no latching).
  std::uint32_t step(const typename Kernel::Inputs& in, double dt, typename Kernel::VectorA& command) {
    command.setZero();
    if (!std::isfinite(in.q.sum()) || !(dt > 0) || !std::isfinite(dt)) return kFaultNonFiniteInput;
    for (int i = 0; i < nz; ++i) {
      if (!in.valid[static_cast<std::size_t>(i)]) continue;
      if (!std::isfinite(in.z[i])) return kFaultNonFiniteInput;
      if (std::abs(in.z[i]) > measurement_limit_[i]) return kFaultImplausibleMeasurement;
    }
    if (!resolve(in.q)) return kFaultResolution;
    // L_f^-1 L_q and L_f^-1 L_u, block by block.
    Task::loop_jacobians(P_, in.q, f_hat_, u_hat_, l_, J_);
    const Eigen::Map<const MatrixX> Lq(J_.Lq.data(), nl, nq), Lu(J_.Lu.data(), nl, nu);
    for (int i = 0; i < nloops; ++i) {
      lu_.compute(Eigen::Map<const MatrixX>(J_.Lf[static_cast<std::size_t>(i)].data(), 6, 6));
      if (!(std::abs(lu_.determinant()) > 1e-14)) return kFaultSingularLoop;
      Xq_.middleRows(6 * i, 6) = lu_.solve(Lq.middleRows(6 * i, 6));
      Xu_.middleRows(6 * i, 6) = lu_.solve(Lu.middleRows(6 * i, 6));
    }
    // A and B.
    Task::output_jacobians(P_, in.q, f_hat_, y_model_, F_);
    const Eigen::Map<const MatrixX> Fq(F_.dq.data(), ny, nq), Ff(F_.df.data(), ny, nf);
    A_ = Fq;
    A_.noalias() -= Ff * Xq_;
    B_.noalias() = -Ff * Xu_;
    // References and desired rates (ReferenceGenerator::advance, dynamic).
    advance_references(dt);
    for (int i = 0; i < ny; ++i) {
      const int m = Task::output_measurement[static_cast<std::size_t>(i)];
      const bool seen = m < 0 || in.valid[static_cast<std::size_t>(m)];
      const double y = m < 0 ? y_model_[i] : in.z[m];
      const bool active = seen && output_weight_[i] > 0;
      weight_[i] = active ? output_weight_[i] : 0.0;
      ydot_[i] = seen ? vd_[i] + gain_[i] * (yd_[i] - y) : 0.0;
    }
    rhs_ = ydot_;
    rhs_.noalias() -= B_ * u_rate_;
    // S(chi_q) and the solve (TaskController::update_actuation and solve, dynamic).
    update_actuation(in.q);
    solve();
    if (!std::isfinite(command_.sum())) return kFaultNonFiniteCommand;
    // Limits (CommandLimiter::apply, dynamic).
    double vscale = 1.0, ascale = 1.0;
    for (int i = 0; i < na; ++i) {
      const double m = std::abs(command_[i]);
      if (m > max_velocity_[i]) vscale = std::min(vscale, max_velocity_[i] / m);
    }
    command_ *= vscale;
    delta_ = command_ - last_;
    for (int i = 0; i < na; ++i) {
      const double m = std::abs(delta_[i]), allowed = max_acceleration_[i] * dt;
      if (m > allowed) ascale = std::min(ascale, allowed / m);
    }
    command_ = last_ + ascale * delta_;
    last_ = command_;
    command = command_;
    return kFaultNone;
  }

 private:
  bool resolve(const typename Task::VectorQ& q) {
    Eigen::Map<VectorX> f(f_hat_.data(), nf);
    const Eigen::Map<const VectorX> l(l_.data(), nl);
    for (int it = 0;; ++it) {
      Task::feature_jacobians(P_, q, f_hat_, u_hat_, l_, Lf_);
      const double residual = l.cwiseAbs().maxCoeff();
      if (!std::isfinite(residual)) return false;
      if (residual <= resolution_.tolerance) return true;
      if (it >= resolution_.max_iterations) return false;
      for (int i = 0; i < nloops; ++i) {
        lu_.compute(Eigen::Map<const MatrixX>(Lf_[static_cast<std::size_t>(i)].data(), 6, 6));
        step_ = lu_.solve(-l.segment(6 * i, 6));
        const double biggest = step_.cwiseAbs().maxCoeff();
        if (!(biggest <= resolution_.max_step)) step_ *= resolution_.max_step / biggest;
        if (!std::isfinite(step_.sum())) return false;
        f.segment(6 * i, 6) += step_;
      }
    }
  }

  void advance_references(double dt) {
    for (int i = 0; i < ny; ++i) {
      const double e = target_[i] - yd_[i];
      if (!std::isfinite(max_rate_[i]) && !std::isfinite(max_accel_[i])) {
        yd_[i] = target_[i];
        vd_[i] = 0;
        continue;
      }
      const double adt = max_accel_[i] * dt;
      const double stoppable =
          std::isfinite(adt) ? adt * (std::sqrt(0.25 + 2.0 * std::abs(e) / (adt * dt)) - 0.5) : INFINITY;
      const double v_wanted = std::copysign(std::min({max_rate_[i], stoppable, std::abs(e) / dt}), e);
      const double dv = std::clamp(v_wanted - vd_[i], -max_accel_[i] * dt, max_accel_[i] * dt);
      vd_[i] = std::clamp(vd_[i] + dv, -max_rate_[i], max_rate_[i]);
      yd_[i] += vd_[i] * dt;
      if ((target_[i] - yd_[i]) * e <= 0) {
        yd_[i] = target_[i];
        vd_[i] = 0;
      }
    }
  }

  void update_actuation(const typename Task::VectorQ& q) {
    S_.setZero();
    int col = 0;
    for (int j = 0; j < nq; ++j) {
      if (TaskController<Task>::is_cart_coordinate(j)) continue;
      S_(j, col++) = 1.0;
    }
    if constexpr (Task::has_differential_drive) {
      const Eigen::Matrix<double, 3, 2> M =
          cart_rate_matrix(q[Task::drive_x], q[Task::drive_y], Task::wheel_radius(P_), Task::track(P_));
      const int rows[3] = {Task::drive_x, Task::drive_y, Task::drive_psi};
      for (int r = 0; r < 3; ++r) S_.block(rows[r], na - 2, 1, 2) = M.row(r);
    }
  }

  void solve() {
    Aa_.noalias() = A_ * S_;
    for (int i = 0; i < ny; ++i) {
      const double w = weight_[i] > 0 ? std::sqrt(weight_[i]) : 0.0;
      Aa_.row(i) *= w;
      bs_[i] = w * rhs_[i];
    }
    for (int j = 0; j < na; ++j) inv_sqrt_wq_[j] = 1.0 / std::sqrt(actuator_weight_[j]);
    Aa_ = Aa_ * inv_sqrt_wq_.asDiagonal();
    M_.noalias() = Aa_.transpose() * Aa_;
    eig_.compute(M_);
    const VectorX& lambda = eig_.eigenvalues();
    const double sigma_max = std::sqrt(std::max(lambda[na - 1], 0.0));
    const double cut = controller_.rank_tolerance * sigma_max;
    double sigma_min = sigma_max;
    int rank = 0;
    for (int i = 0; i < na; ++i) {
      const double s = std::sqrt(std::max(lambda[i], 0.0));
      if (s > cut && s > 0) {
        sigma_min = std::min(sigma_min, s);
        ++rank;
      }
    }
    const double eps = controller_.singular_threshold;
    double damping2 = 0;
    if (rank > 0 && sigma_min < eps) {
      const double r = sigma_min / eps;
      damping2 = controller_.max_damping * controller_.max_damping * (1.0 - r * r);
    }
    atb_.noalias() = Aa_.transpose() * bs_;
    coeff_.noalias() = eig_.eigenvectors().transpose() * atb_;
    for (int i = 0; i < na; ++i) {
      const double s = std::sqrt(std::max(lambda[i], 0.0));
      coeff_[i] = (rank > 0 && s > cut && s > 0) ? coeff_[i] / (lambda[i] + damping2) : 0.0;
    }
    command_.noalias() = eig_.eigenvectors() * coeff_;
    command_ = inv_sqrt_wq_.asDiagonal() * command_;
  }

  ResolutionSettings resolution_;
  typename TaskController<Task>::Settings controller_;
  typename Task::VectorP P_;
  typename Task::VectorF f_hat_;
  typename Task::VectorU u_hat_;
  // The generated functions' own output containers (fixed size by their signatures).
  typename Task::VectorL l_;
  typename Task::FeatureBlocks Lf_;
  typename Task::LoopJacobians J_;
  typename Task::OutputJacobians F_;
  typename Task::VectorY y_model_;
  // Everything the kernel computes with: dynamic size.
  VectorX u_rate_, gain_, output_weight_, actuator_weight_, max_velocity_, max_acceleration_,
      measurement_limit_;
  VectorX last_, delta_, step_, bs_, weight_, ydot_, rhs_, inv_sqrt_wq_, atb_, coeff_, command_;
  VectorX yd_, vd_, target_, max_rate_, max_accel_;
  Eigen::PartialPivLU<MatrixX> lu_;
  MatrixX Xq_, Xu_, A_, B_, S_, Aa_, M_;
  Eigen::SelfAdjointEigenSolver<MatrixX> eig_;
};

}  // namespace tasc::bench
