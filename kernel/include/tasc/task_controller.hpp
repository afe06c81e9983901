// The task controller of De Schutter et al. (2007), "direct control using the measurable
// outputs" (the seed's section 2, Fig. 6).
//
// Outputs y = f(chi_q, chi_f) with chi_f tied to chi_q and chi_u by the loop constraints
// l = 0, so (L_f^-1 applied block by block, L_f being block diagonal)
//     ydot = A chi_q' + B chi_u',   A = F_q - F_f L_f^-1 L_q,   B = -F_f L_f^-1 L_u.
// Desired output rates ydot° = ydot_d + K_p (y_d - z). The robot is driven through its
// actuated velocities qa' (joints, then left/right wheel): chi_q' = S(chi_q) qa', where the
// cart rows of S are eq. (15) ("modifying the Jacobians"). The controller solves
//     (A S) qa' = ydot° - B chi_u'
// in the weighted, damped least-squares sense: per-output constraint weights W_y (0 drops a
// constraint: a sensor that cannot see), per-actuator weights W_q (cost of moving it),
// minimum-norm in the null space, and damping that grows as the smallest singular value of
// the weighted system falls below a threshold (no huge velocities near singularities).
#pragma once

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "differential_drive.hpp"

namespace tasc {

struct ControllerSolveInfo {
  double sigma_min = 0;  // smallest singular value of the weighted system above the rank threshold
  double sigma_max = 0;
  double damping = 0;  // lambda applied
  int rank = 0;
  int active_outputs = 0;
};

template <class Task>
class TaskController {
 public:
  static constexpr int nq = Task::nq, nu = Task::nu, ny = Task::ny, na = Task::na, nl = Task::nl;
  using VectorP = typename Task::VectorP;
  using VectorQ = typename Task::VectorQ;
  using VectorU = typename Task::VectorU;
  using VectorY = typename Task::VectorY;
  using VectorA = Eigen::Matrix<double, na, 1>;
  using MatrixYQ = Eigen::Matrix<double, ny, nq>;
  using MatrixYU = Eigen::Matrix<double, ny, nu>;
  using MatrixYA = Eigen::Matrix<double, ny, na>;
  using MatrixQA = Eigen::Matrix<double, nq, na>;
  using MatrixAA = Eigen::Matrix<double, na, na>;

  /// The lowest rank tolerance the normal-matrix solve can resolve: 10 sqrt(na eps).
  static inline const double kRankFloor = 10 * std::sqrt(na * std::numeric_limits<double>::epsilon());

  struct Settings {
    double singular_threshold = 0.05;  // epsilon: damping starts when sigma_min < epsilon
    double max_damping = 0.05;         // lambda at sigma_min = 0
    /// sigma below rank_tolerance * sigma_max is null space. The singular values come from the
    /// eigenvalues of the normal matrix, whose rounding error is about na eps lambda_max: a
    /// singular value below sqrt(na eps) sigma_max (4e-8 for 8 actuators) is noise, and a
    /// tolerance under kRankFloor is raised to it (else the rank of a rank-deficient system, e.g.
    /// with the camera's outputs off, is decided by rounding, and with it the damping).
    double rank_tolerance = 1e-6;
  };

  explicit TaskController(const Settings& s = {}) : settings_(s) {
    S_.setZero();
    A_.setZero();
    B_.setZero();
    Xq_.setZero();
    Xu_.setZero();
  }
  Settings& settings() { return settings_; }

  /// L_f^-1 L_q and L_f^-1 L_u, block by block. Returns false if an L_f block is singular.
  bool factor_loops(const typename Task::LoopJacobians& J) {
    for (int i = 0; i < Task::nloops; ++i) {
      lu_.compute(J.Lf[static_cast<size_t>(i)]);
      if (!(std::abs(lu_.determinant()) > 1e-14)) return false;
      Xq_.template middleRows<6>(6 * i).noalias() = lu_.solve(J.Lq.template middleRows<6>(6 * i));
      Xu_.template middleRows<6>(6 * i).noalias() = lu_.solve(J.Lu.template middleRows<6>(6 * i));
    }
    return true;
  }

  /// A = F_q - F_f L_f^-1 L_q and B = -F_f L_f^-1 L_u (after factor_loops()).
  void linearize(const typename Task::OutputJacobians& F) {
    A_ = F.dq;
    A_.noalias() -= F.df * Xq_;
    B_.noalias() = -F.df * Xu_;
  }

  /// S(chi_q): identity for the non-cart coordinates, eq. (15) for the cart rows.
  void update_actuation(const VectorP& P, const VectorQ& q) {
    S_.setZero();
    int col = 0;
    for (int j = 0; j < nq; ++j) {
      if (is_cart_coordinate(j)) continue;
      S_(j, col++) = 1.0;
    }
    if constexpr (Task::has_differential_drive) {
      const Eigen::Matrix<double, 3, 2> M =
          cart_rate_matrix(q[Task::drive_x], q[Task::drive_y], Task::wheel_radius(P), Task::track(P));
      const int rows[3] = {Task::drive_x, Task::drive_y, Task::drive_psi};
      for (int r = 0; r < 3; ++r) S_.template block<1, 2>(rows[r], na - 2) = M.row(r);
    }
  }

  static constexpr bool is_cart_coordinate(int j) {
    if constexpr (Task::has_differential_drive)
      return j == Task::drive_x || j == Task::drive_y || j == Task::drive_psi;
    else
      return false;
  }

  /// Solves (A S) qa' = rhs with weights. `output_weight` 0 switches a constraint off.
  ControllerSolveInfo solve(const VectorY& rhs, const VectorY& output_weight, const VectorA& actuator_weight,
                            VectorA& qa_dot) {
    ControllerSolveInfo info;
    Aa_.noalias() = A_ * S_;
    // Scaled system: As = diag(sqrt(wy)) A S diag(1/sqrt(wq)), bs = diag(sqrt(wy)) rhs.
    for (int i = 0; i < ny; ++i) {
      const double w = output_weight[i] > 0 ? std::sqrt(output_weight[i]) : 0.0;
      if (w > 0) ++info.active_outputs;
      Aa_.row(i) *= w;
      bs_[i] = w * rhs[i];
    }
    for (int j = 0; j < na; ++j) inv_sqrt_wq_[j] = 1.0 / std::sqrt(actuator_weight[j]);
    Aa_ = Aa_ * inv_sqrt_wq_.asDiagonal();
    M_.noalias() = Aa_.transpose() * Aa_;
    eig_.compute(M_);
    const auto& lambda = eig_.eigenvalues();  // ascending, sigma_i^2
    const double smax2 = std::max(lambda[na - 1], 0.0);
    info.sigma_max = std::sqrt(smax2);
    const double cut = std::max(settings_.rank_tolerance, kRankFloor) * info.sigma_max;
    info.sigma_min = info.sigma_max;
    for (int i = 0; i < na; ++i) {
      const double s = std::sqrt(std::max(lambda[i], 0.0));
      if (s > cut && s > 0) {
        info.sigma_min = std::min(info.sigma_min, s);
        ++info.rank;
      }
    }
    const double eps = settings_.singular_threshold;
    double damping2 = 0;
    if (info.rank > 0 && info.sigma_min < eps) {
      const double r = info.sigma_min / eps;
      damping2 = settings_.max_damping * settings_.max_damping * (1.0 - r * r);
    }
    info.damping = std::sqrt(damping2);
    // x = V diag(c) V^T As^T bs with c_i = 1/(sigma_i^2 + lambda^2), 0 in the null space.
    atb_.noalias() = Aa_.transpose() * bs_;
    coeff_.noalias() = eig_.eigenvectors().transpose() * atb_;
    for (int i = 0; i < na; ++i) {
      const double s = std::sqrt(std::max(lambda[i], 0.0));
      coeff_[i] = (info.rank > 0 && s > cut && s > 0) ? coeff_[i] / (lambda[i] + damping2) : 0.0;
    }
    qa_dot.noalias() = eig_.eigenvectors() * coeff_;
    qa_dot = inv_sqrt_wq_.asDiagonal() * qa_dot;
    return info;
  }

  const MatrixYQ& A() const { return A_; }
  const MatrixYU& B() const { return B_; }
  const MatrixQA& S() const { return S_; }
  /// L_f^-1 L_u, for the estimator's measurement Jacobian (H_u = -H_f L_f^-1 L_u).
  const Eigen::Matrix<double, nl, nu>& Lf_inv_Lu() const { return Xu_; }
  const Eigen::Matrix<double, nl, nq>& Lf_inv_Lq() const { return Xq_; }

 private:
  Settings settings_;
  MatrixQA S_;
  MatrixYQ A_;
  MatrixYU B_;
  Eigen::Matrix<double, nl, nq> Xq_;
  Eigen::Matrix<double, nl, nu> Xu_;
  Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu_;
  MatrixYA Aa_;
  VectorY bs_;
  VectorA inv_sqrt_wq_, atb_, coeff_;
  MatrixAA M_;
  Eigen::SelfAdjointEigenSolver<MatrixAA> eig_;
};

}  // namespace tasc
