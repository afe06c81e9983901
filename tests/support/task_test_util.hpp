// Small helpers shared by the task tests: nominal vectors of a compiled task and random
// configurations around them (fixed-size API, no TaskModel in between).
#pragma once

#include <tasc/task.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <span>

namespace tasc::test {

template <class Vector>
Vector nominal_of(std::span<const CoordinateInfo> coords) {
  Vector v;
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = coords[static_cast<std::size_t>(i)].nominal;
  return v;
}

template <class Task>
typename Task::VectorQ nominal_q() {
  return nominal_of<typename Task::VectorQ>(Task::info().robot);
}
template <class Task>
typename Task::VectorF nominal_f() {
  return nominal_of<typename Task::VectorF>(Task::info().feature);
}
template <class Task>
typename Task::VectorU nominal_u() {
  return nominal_of<typename Task::VectorU>(Task::info().uncertainty);
}

/// v + spread * uniform(-1, 1) per entry.
template <class Vector>
Vector perturbed(Vector v, double spread, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] += spread * unit(rng);
  return v;
}

template <class Derived>
double max_abs(const Eigen::MatrixBase<Derived>& m) {
  return m.size() == 0 ? 0.0 : m.cwiseAbs().maxCoeff();
}

/// a - b wrapped to (-pi, pi].
inline double angle_difference(double a, double b) {
  return std::remainder(a - b, 2 * M_PI);
}

}  // namespace tasc::test
