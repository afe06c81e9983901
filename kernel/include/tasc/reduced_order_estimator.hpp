// Reduced-order estimator (the seed: "reduced-order observers for estimation of only the
// required parameters"): an extended Kalman filter over a selectable subset of chi_u with
// a random-walk model. Unselected uncertainty coordinates stay at their nominal values.
//
// Measurement Jacobian through the loop constraints: z = h(chi_q, chi_f), l(chi_q, chi_f,
// chi_u) = 0  =>  dz/dchi_u = H_u = -H_f L_f^-1 L_u, restricted to the subset's columns.
// After each update the caller re-resolves chi_f so that l(chi_q, chi_f, chi_u) = 0 holds.
// The kernel passes only the measurements that are new samples this cycle, those captured
// before the cycle compensated to the current state (docs/kernel.md, "Measurement ages"):
// a reading held between the frames of a slower sensor is never used twice.
//
// Storage is fixed-capacity (at most nu states, nz measurements): the subset is chosen at
// run time without any allocation.
#pragma once

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <span>

namespace tasc {

struct EstimatorUpdateInfo {
  int used = 0;      // measurements used in the update
  int rejected = 0;  // valid measurements rejected by the innovation gate
  double max_normalized_innovation = 0;
};

template <class Task>
class ReducedOrderEstimator {
 public:
  static constexpr int nu = Task::nu, nz = Task::nz, nf = Task::nf, nl = Task::nl;
  using VectorU = typename Task::VectorU;
  using VectorZ = typename Task::VectorZ;
  using StateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, nu, 1>;
  using Covariance = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, nu, nu>;

  struct Settings {
    double initial_std = 0.02;  // prior standard deviation of each state (m or rad)
    double process_std = 1e-4;  // random-walk intensity, per sqrt(second)
    VectorZ measurement_std = VectorZ::Constant(1e-3);
    double gate = 6.0;  // reject |innovation| > gate * sqrt(S_ii)
  };

  ReducedOrderEstimator() { configure({}, Settings{}); }

  /// Selects the estimated uncertainty coordinates (indices into chi_u) and resets.
  /// Returns false if an index is out of range or repeated (then nothing is estimated).
  bool configure(std::span<const int> subset, const Settings& s) {
    settings_ = s;
    n_ = 0;
    std::array<bool, nu> seen{};
    for (int idx : subset) {
      if (idx < 0 || idx >= nu || seen[static_cast<size_t>(idx)] || n_ >= nu) {
        n_ = 0;
        return false;
      }
      seen[static_cast<size_t>(idx)] = true;
      index_[static_cast<size_t>(n_++)] = idx;
    }
    reset();
    return true;
  }

  int size() const { return n_; }
  int index(int k) const { return index_[static_cast<size_t>(k)]; }
  const Covariance& covariance() const { return P_; }

  /// Re-initialises the covariance from the prior (the estimate is the caller's).
  void reset() {
    P_.setZero(n_, n_);
    P_.diagonal().setConstant(settings_.initial_std * settings_.initial_std);
    pending_ = false;
  }
  /// True if the covariance is finite (a polluted filter is re-initialised by reset()).
  bool healthy() const { return n_ == 0 || std::isfinite(P_.sum()); }
  const Settings& settings() const { return settings_; }

  /// Random walk: the estimate stays, its covariance grows. Pending until commit().
  void predict(double dt) {
    pending_ = n_ > 0;
    if (n_ == 0) return;
    Pnew_ = P_;
    Pnew_.diagonal().array() += settings_.process_std * settings_.process_std * dt;
  }

  /// One EKF update after predict(), pending until commit(): the correction of u_hat goes
  /// into `u_new` (a copy of u_hat with the subset's entries corrected), the covariance
  /// into the filter's pending state. A cycle that fails after the update drops both, so a
  /// faulted cycle leaves the filter as it was.
  /// Lf_inv_Lu = L_f^-1 L_u and Hf = H_f at the current (chi_q, chi_f_hat, chi_u_hat);
  /// z_model = h(chi_q, chi_f_hat).
  template <class MatLfLu, class MatHf>
  EstimatorUpdateInfo update(const VectorZ& z_measured, const std::array<bool, nz>& valid,
                             const VectorZ& z_model, const MatHf& Hf, const MatLfLu& Lf_inv_Lu,
                             VectorU& u_new) {
    EstimatorUpdateInfo info;
    if (n_ == 0) return info;
    if (!pending_) predict(0.0);
    const Covariance& Pp = Pnew_;  // the predicted covariance
    // H_u for every measurement, subset columns only.
    Hfull_.resize(nz, n_);
    for (int k = 0; k < n_; ++k)
      Hfull_.col(k).noalias() = -(Hf * Lf_inv_Lu.col(index_[static_cast<size_t>(k)]));
    // Innovation gate, per measurement, against its own predicted spread.
    rows_ = 0;
    for (int i = 0; i < nz; ++i) {
      if (!valid[static_cast<size_t>(i)]) continue;
      const double nu_i = z_measured[i] - z_model[i];
      const double r = settings_.measurement_std[i];
      const double s_ii = (Hfull_.row(i) * Pp * Hfull_.row(i).transpose())(0, 0) + r * r;
      const double normalized = std::abs(nu_i) / std::sqrt(s_ii);
      if (!std::isfinite(normalized)) {
        ++info.rejected;
        continue;
      }
      info.max_normalized_innovation = std::max(info.max_normalized_innovation, normalized);
      if (normalized > settings_.gate) {
        ++info.rejected;
        continue;
      }
      used_[static_cast<size_t>(rows_++)] = i;
    }
    info.used = rows_;
    if (rows_ == 0) return info;
    H_.resize(rows_, n_);
    innovation_.resize(rows_);
    Rdiag_.resize(rows_);
    for (int r = 0; r < rows_; ++r) {
      const int i = used_[static_cast<size_t>(r)];
      H_.row(r) = Hfull_.row(i);
      innovation_[r] = z_measured[i] - z_model[i];
      Rdiag_[r] = settings_.measurement_std[i] * settings_.measurement_std[i];
    }
    PHt_.noalias() = Pp * H_.transpose();
    S_.noalias() = H_ * PHt_;
    S_.diagonal() += Rdiag_;
    ldlt_.compute(S_);
    // K = P H^T S^-1  (computed as (S^-1 H P)^T; S symmetric)
    Kt_ = ldlt_.solve(PHt_.transpose());
    dx_.noalias() = Kt_.transpose() * innovation_;
    // Joseph form keeps P symmetric positive definite: P = (I-KH) P (I-KH)^T + K R K^T.
    IKH_.setIdentity(n_, n_);
    IKH_.noalias() -= Kt_.transpose() * H_;
    Ptmp_.noalias() = IKH_ * Pp;
    Pnew_.noalias() = Ptmp_ * IKH_.transpose();
    Pnew_.noalias() += Kt_.transpose() * Rdiag_.asDiagonal() * Kt_;
    for (int k = 0; k < n_; ++k) u_new[index_[static_cast<size_t>(k)]] += dx_[k];
    return info;
  }

  /// The cycle succeeded: the pending prediction and update become the filter's state.
  void commit() {
    if (pending_) P_ = Pnew_;
    pending_ = false;
  }
  /// The cycle failed: the pending prediction and update are dropped.
  void discard() { pending_ = false; }

 private:
  Settings settings_;
  int n_ = 0, rows_ = 0;
  std::array<int, nu> index_{};
  std::array<int, nz> used_{};
  Covariance P_, Pnew_, IKH_, Ptmp_;
  bool pending_ = false;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, nz, nu> Hfull_, H_, Kt_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, nu, nz> PHt_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, nz, nz> S_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, nz, 1> innovation_, Rdiag_;
  StateVector dx_;
  Eigen::LDLT<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, nz, nz>> ldlt_;
};

}  // namespace tasc
