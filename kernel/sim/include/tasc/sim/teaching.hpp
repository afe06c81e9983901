// Reference teaching (the study's compute_ref.m): the robot is guided to a desired tool
// pose on the workpiece in the real cell, i.e. under the uncertainty present at teaching
// time, and the references are what the sensors measure there. Trajectories taught with
// constant uncertainty are always feasible with respect to the loop constraints (seed,
// section 2, "Reference generator").
//
// Not real-time: it iterates with dynamic-size linear algebra.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <vector>

namespace tasc::sim {

template <class Task>
struct TeachingResult {
  bool ok = false;
  int iterations = 0;
  double residual = 0;  // max |l_loop| at the taught configuration
  typename Task::VectorQ q;
  typename Task::VectorF f;
  typename Task::VectorZ z;
  std::array<bool, Task::nz> valid{};
};

/// Finds chi_q (only the coordinates in `free`) such that loop `loop` closes with its feature
/// block at `features` (6 values, the loop's feature group order) under the uncertainty
/// `u_teach`, starting from `q_start`; then measures there.
template <class Task>
TeachingResult<Task> teach(const typename Task::VectorP& P, const typename Task::VectorQ& q_start,
                           const typename Task::VectorU& u_teach, int loop,
                           const Eigen::Matrix<double, 6, 1>& features, const std::vector<int>& free,
                           int max_iterations = 100) {
  TeachingResult<Task> r;
  r.q = q_start;
  typename Task::VectorF f = Task::VectorF::Zero();
  const int row = 6 * loop;
  f.template segment<6>(row) = features;
  typename Task::LoopJacobians J;
  typename Task::VectorL l;
  Eigen::MatrixXd Jf(6, static_cast<Eigen::Index>(free.size()));
  for (r.iterations = 0; r.iterations < max_iterations; ++r.iterations) {
    Task::loop_jacobians(P, r.q, f, u_teach, l, J);
    r.residual = l.template segment<6>(row).cwiseAbs().maxCoeff();
    if (r.residual < 1e-12) break;
    for (size_t k = 0; k < free.size(); ++k)
      Jf.col(static_cast<Eigen::Index>(k)) = J.Lq.template block<6, 1>(row, free[k]);
    Eigen::VectorXd step = Jf.completeOrthogonalDecomposition().solve(-l.template segment<6>(row));
    const double biggest = step.cwiseAbs().maxCoeff();
    if (!std::isfinite(biggest)) return r;
    if (biggest > 0.3) step *= 0.3 / biggest;
    for (size_t k = 0; k < free.size(); ++k) r.q[free[k]] += step[static_cast<Eigen::Index>(k)];
  }
  if (r.residual > 1e-9) return r;
  if (!Task::features_direct(P, r.q, u_teach, f)) return r;
  r.f = f;
  Task::measurements(P, r.q, f, r.z);
  Task::measurement_domain(P, r.q, f, r.valid);
  r.ok = true;
  return r;
}

}  // namespace tasc::sim
