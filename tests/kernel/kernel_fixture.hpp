// A RoSta kernel at a realistic operating point, shared by the kernel tests.
#pragma once

#include <rosta/rosta.hpp>
#include <tasc/simulated_sensors.hpp>
#include <tasc/task_kernel.hpp>
#include <tasc/teaching.hpp>

#include <stdexcept>
#include <vector>

namespace tasc::test {

using Rosta = tasc::tasks::rosta::Task;
using RostaKernel = TaskKernel<Rosta>;

struct RostaScene {
  Rosta::VectorP P = Rosta::default_parameters();
  Rosta::VectorU u = RostaKernel::nominal_uncertainty();
  Rosta::VectorQ q_taught, q;
  Rosta::VectorY targets;
  RostaKernel::Inputs in;

  /// Teaches the pressed, aligned pose (a.z = -5 mm: -10 N) and starts `offset` away from it.
  explicit RostaScene(double offset = 0.02) {
    Rosta::VectorQ q0;
    for (int i = 0; i < Rosta::nq; ++i) q0[i] = Rosta::info().robot[static_cast<size_t>(i)].nominal;
    Eigen::Matrix<double, 6, 1> fa = Eigen::Matrix<double, 6, 1>::Zero();
    fa[5] = -0.005;
    const auto t = teach<Rosta>(P, q0, u, 0, fa, {0, 1, 2, 3, 4, 5});
    if (!t.ok) throw std::runtime_error("teaching failed");
    q_taught = t.q;
    for (int i = 0; i < Rosta::ny; ++i) targets[i] = t.z[Rosta::output_measurement[static_cast<size_t>(i)]];
    q = q_taught;
    for (int i = 0; i < 6; ++i) q[i] += offset * (i % 2 ? -1 : 1);
    measure();
  }

  void measure() {
    SimulatedSensors<Rosta> sensors(P, u, Rosta::VectorZ::Zero(), 1);
    if (!sensors.measure(q, in.z, in.valid)) throw std::runtime_error("no true features");
    in.q = q;
  }

  RostaKernel::Settings settings(bool estimate = false) const {
    RostaKernel::Settings s;
    s.estimate = estimate;
    if (estimate) {
      s.estimated_count = 6;
      for (int k = 0; k < 6; ++k) s.estimated[static_cast<size_t>(k)] = k;  // workpiece
    }
    return s;
  }

  /// A kernel started at the scene, references at the taught targets.
  RostaKernel make_kernel(bool estimate = false) const {
    RostaKernel k(settings(estimate));
    Rosta::VectorF f = Rosta::VectorF::Zero();
    Rosta::features_direct(P, q, u, f);
    if (!k.start(q, f, targets)) throw std::runtime_error("start failed");
    return k;
  }
};

}  // namespace tasc::test
