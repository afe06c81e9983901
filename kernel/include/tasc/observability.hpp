// Observability of a chi_u subset at an operating point: the singular values of the
// stacked measurement Jacobian H_u = -H_f L_f^-1 L_u over the subset (valid measurements
// only, or all of them) and the directions that measurements cannot see — the analysis the seed calls
// non-trivial and leaves to the user. Not real-time.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <vector>

namespace tasc {

struct ObservabilityReport {
  Eigen::VectorXd singular_values;  // descending
  Eigen::MatrixXd directions;       // columns: right singular vectors (in subset coordinates)
  int rank = 0;                     // singular values above tolerance * largest
  int measurements_used = 0;
};

template <class Task>
ObservabilityReport observability(const typename Task::VectorP& P, const typename Task::VectorQ& q,
                                  const typename Task::VectorF& f, const typename Task::VectorU& u,
                                  const std::vector<int>& subset, bool only_valid = false,
                                  double tolerance = 1e-6) {
  typename Task::LoopJacobians J;
  typename Task::VectorL l;
  typename Task::MeasurementJacobians H;
  typename Task::VectorZ z;
  std::array<bool, Task::nz> valid{};
  Task::loop_jacobians(P, q, f, u, l, J);
  Task::measurement_jacobians(P, q, f, z, H);
  Task::measurement_domain(P, q, f, valid);
  if (!only_valid) valid.fill(true);  // the model's structure, as in operation (in contact, in view)
  Eigen::MatrixXd Xu(Task::nl, Task::nu);
  for (int i = 0; i < Task::nloops; ++i)
    Xu.middleRows(6 * i, 6) = J.Lf[static_cast<size_t>(i)].partialPivLu().solve(J.Lu.middleRows(6 * i, 6));
  const Eigen::MatrixXd Hu_all = -(Eigen::MatrixXd(H.df) * Xu);
  ObservabilityReport r;
  std::vector<int> rows;
  for (int i = 0; i < Task::nz; ++i)
    if (valid[static_cast<size_t>(i)]) rows.push_back(i);
  r.measurements_used = static_cast<int>(rows.size());
  Eigen::MatrixXd Hu(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(subset.size()));
  for (size_t a = 0; a < rows.size(); ++a)
    for (size_t b = 0; b < subset.size(); ++b)
      Hu(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) = Hu_all(rows[a], subset[b]);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Hu, Eigen::ComputeFullV);
  r.singular_values = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(subset.size()));
  r.singular_values.head(svd.singularValues().size()) = svd.singularValues();
  r.directions = svd.matrixV();
  const double top = r.singular_values.size() ? r.singular_values[0] : 0.0;
  for (Eigen::Index i = 0; i < r.singular_values.size(); ++i)
    if (r.singular_values[i] > tolerance * top && r.singular_values[i] > 0) ++r.rank;
  return r;
}

}  // namespace tasc
