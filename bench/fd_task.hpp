// The seed's way to get the Jacobians: numeric differentiation. FiniteDifferenceTask<Task>
// is the compiled task with its four Jacobian functions replaced by central differences
// of the generated VALUE functions (loop_constraints, outputs, measurements); everything
// else (sizes, parameters, eq. (15), info) is the task's. TaskKernel<FiniteDifferenceTask<
// Task>> is therefore exactly TaskKernel::step, the same resolver, estimator and
// controller code, only with every Jacobian filled by finite differences:
//
//   feature_jacobians   (Newton on chi_f)  1 + 2 nf          loop_constraints calls
//   loop_jacobians      (L_q, L_f, L_u)    1 + 2 (nq+nf+nu)  loop_constraints calls
//   output_jacobians    (F_q, F_f)         1 + 2 (nq+nf)     outputs calls
//   measurement_jacobians (H_q, H_f)       1 + 2 (nq+nf)     measurements calls
//
// For RoSta that is 49, 127, 67 and 67 calls. loop_constraints evaluates all loops at
// once, so a feature coordinate (which touches one loop) costs a full call, as it would
// for any user of the generated value code. Step h = 1e-5 max(1, |x|), as `tasc task
// check` and tasc-bench-task use. Fixed size, no allocation.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace tasc::bench {

template <class Base>
struct FiniteDifferenceTask : Base {
  using Base::nf;
  using Base::nq;
  using Base::nu;
  using typename Base::VectorF;
  using typename Base::VectorL;
  using typename Base::VectorP;
  using typename Base::VectorQ;
  using typename Base::VectorU;
  using typename Base::VectorY;
  using typename Base::VectorZ;

  static constexpr double kStep = 1e-5;
  static double step_for(double x) { return kStep * std::max(1.0, std::abs(x)); }

  static void feature_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f, const VectorU& u,
                                VectorL& l, typename Base::FeatureBlocks& Lf) {
    Base::loop_constraints(P, q, f, u, l);
    VectorF x = f;
    VectorL plus, minus;
    for (int j = 0; j < nf; ++j) {
      const double c = x[j], h = step_for(c);
      x[j] = c + h;
      Base::loop_constraints(P, q, x, u, plus);
      x[j] = c - h;
      Base::loop_constraints(P, q, x, u, minus);
      x[j] = c;
      const int loop = j / 6;
      Lf[static_cast<std::size_t>(loop)].col(j % 6) =
          (plus - minus).template segment<6>(6 * loop) * (1.0 / (2.0 * h));
    }
  }

  static void loop_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f, const VectorU& u,
                             VectorL& l, typename Base::LoopJacobians& J) {
    feature_jacobians(P, q, f, u, l, J.Lf);
    VectorL plus, minus;
    VectorQ xq = q;
    for (int j = 0; j < nq; ++j) {
      const double c = xq[j], h = step_for(c);
      xq[j] = c + h;
      Base::loop_constraints(P, xq, f, u, plus);
      xq[j] = c - h;
      Base::loop_constraints(P, xq, f, u, minus);
      xq[j] = c;
      J.Lq.col(j) = (plus - minus) * (1.0 / (2.0 * h));
    }
    VectorU xu = u;
    for (int j = 0; j < nu; ++j) {
      const double c = xu[j], h = step_for(c);
      xu[j] = c + h;
      Base::loop_constraints(P, q, f, xu, plus);
      xu[j] = c - h;
      Base::loop_constraints(P, q, f, xu, minus);
      xu[j] = c;
      J.Lu.col(j) = (plus - minus) * (1.0 / (2.0 * h));
    }
  }

  template <class Vector, class Jacobians, class Function>
  static void equation_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f, Vector& v,
                                 Jacobians& D, Function value) {
    value(P, q, f, v);
    Vector plus, minus;
    VectorQ xq = q;
    for (int j = 0; j < nq; ++j) {
      const double c = xq[j], h = step_for(c);
      xq[j] = c + h;
      value(P, xq, f, plus);
      xq[j] = c - h;
      value(P, xq, f, minus);
      xq[j] = c;
      D.dq.col(j) = (plus - minus) * (1.0 / (2.0 * h));
    }
    VectorF xf = f;
    for (int j = 0; j < nf; ++j) {
      const double c = xf[j], h = step_for(c);
      xf[j] = c + h;
      value(P, q, xf, plus);
      xf[j] = c - h;
      value(P, q, xf, minus);
      xf[j] = c;
      D.df.col(j) = (plus - minus) * (1.0 / (2.0 * h));
    }
  }

  static void output_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f, VectorY& y,
                               typename Base::OutputJacobians& F) {
    equation_jacobians(P, q, f, y, F, [](const VectorP& p, const VectorQ& x, const VectorF& g, VectorY& out) {
      Base::outputs(p, x, g, out);
    });
  }

  static void measurement_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f, VectorZ& z,
                                    typename Base::MeasurementJacobians& H) {
    equation_jacobians(P, q, f, z, H, [](const VectorP& p, const VectorQ& x, const VectorF& g, VectorZ& out) {
      Base::measurements(p, x, g, out);
    });
  }
};

}  // namespace tasc::bench
