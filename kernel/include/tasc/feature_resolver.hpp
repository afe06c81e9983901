// Feature-coordinate resolution: given chi_q and the estimate of chi_u, solve the
// position loop constraints l(chi_q, chi_f, chi_u) = 0 (eq. (4)) for chi_f.
//
// Newton's method on the block-diagonal L_f: every loop owns its 6 feature coordinates,
// so each iteration solves nloops independent 6x6 systems. Warm-started from the last
// cycle's solution, bounded in iterations, and it reports the residual it reached: not
// converging is a fault the caller sees, never a silent wrong answer.
#pragma once

#include <Eigen/LU>
#include <cmath>

namespace tasc {

struct ResolutionSettings {
  int max_iterations = 20;
  double tolerance = 1e-10;  // on max |l_i|
  double max_step = 0.5;     // largest Newton step per coordinate (rad or m), for robustness
};

struct ResolutionResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0;  // max |l_i| at the returned chi_f
};

template <class Task>
class FeatureResolver {
 public:
  using VectorP = typename Task::VectorP;
  using VectorQ = typename Task::VectorQ;
  using VectorF = typename Task::VectorF;
  using VectorU = typename Task::VectorU;
  using VectorL = typename Task::VectorL;

  explicit FeatureResolver(const ResolutionSettings& s = {}) : settings_(s) {}
  const ResolutionSettings& settings() const { return settings_; }

  /// Improves `f` in place (its value on entry is the warm start).
  ResolutionResult resolve(const VectorP& P, const VectorQ& q, const VectorU& u, VectorF& f) {
    ResolutionResult r;
    for (r.iterations = 0;; ++r.iterations) {
      Task::feature_jacobians(P, q, f, u, l_, Lf_);
      r.residual = l_.cwiseAbs().maxCoeff();
      if (!std::isfinite(r.residual)) return r;  // converged = false
      if (r.residual <= settings_.tolerance) {
        r.converged = true;
        return r;
      }
      if (r.iterations >= settings_.max_iterations) return r;
      for (int i = 0; i < Task::nloops; ++i) {
        lu_.compute(Lf_[static_cast<size_t>(i)]);
        Eigen::Matrix<double, 6, 1> step = lu_.solve(-l_.template segment<6>(6 * i));
        const double biggest = step.cwiseAbs().maxCoeff();
        if (!(biggest <= settings_.max_step)) step *= settings_.max_step / biggest;  // also catches NaN
        if (!std::isfinite(step.sum())) return r;
        f.template segment<6>(6 * i) += step;
      }
    }
  }

  const VectorL& residual_vector() const { return l_; }
  const typename Task::FeatureBlocks& feature_jacobian() const { return Lf_; }

 private:
  ResolutionSettings settings_;
  VectorL l_;
  typename Task::FeatureBlocks Lf_;
  Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu_;
};

}  // namespace tasc
