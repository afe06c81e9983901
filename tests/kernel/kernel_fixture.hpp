// A RoSta kernel at a realistic operating point, shared by the kernel tests: the one
// simulated world (tasc::sim::SimulatedWorld) without a disturbance (the true chi_u is the
// nominal one), the pressed, aligned pose taught there (a.z = -5 mm: -10 N) and a start
// `offset` rad away from it on every arm joint (alternating signs), noise-free.
#pragma once

#include <rosta/rosta.hpp>
#include <tasc/sim/world.hpp>
#include <tasc/task_kernel.hpp>

#include <memory>
#include <stdexcept>
#include <vector>

namespace tasc::test {

using Rosta = tasc::tasks::rosta::Task;
using RostaKernel = TaskKernel<Rosta>;

/// The kernel tests' world: no disturbance, the arm `offset` away from the taught pose.
/// Linearizes `c` on the outputs' Jacobians alone (every L_f block the identity, so A = F_q -
/// F_f L_q = F_q for F_f = 0) at chi_q = q: a synthetic system for the controller's solve.
inline void linearize_on(TaskController<Rosta>& c, const Rosta::OutputJacobians& F, const Rosta::VectorQ& q) {
  Rosta::LoopJacobians J;
  for (auto& b : J.Lf) b.setIdentity();
  if (!c.factor_loops(J)) throw std::logic_error("identity L_f blocks did not factor");
  c.linearize(F);
  c.update_actuation(Rosta::default_parameters(), q);
}

inline sim::WorldSettings rosta_scene_world(double offset) {
  sim::WorldSettings w;
  w.disturbance = 0;
  w.start_offset.assign(Rosta::nq, 0.0);
  for (int i = 0; i < 6; ++i) w.start_offset[static_cast<size_t>(i)] = offset * (i % 2 ? -1 : 1);
  w.context = "kernel test";
  return w;
}

struct RostaScene {
  std::shared_ptr<sim::SimulatedWorld<Rosta>> world;
  Rosta::VectorP P = Rosta::default_parameters();
  Rosta::VectorU u = RostaKernel::nominal_uncertainty();
  Rosta::VectorQ q_taught, q;
  Rosta::VectorY targets;
  RostaKernel::Inputs in;

  /// Teaches the pressed, aligned pose (a.z = -5 mm: -10 N) and starts `offset` away from it.
  explicit RostaScene(double offset = 0.02)
      : world(std::make_shared<sim::SimulatedWorld<Rosta>>(rosta_scene_world(offset))) {
    P = world->parameters();
    u = world->true_uncertainty();
    q_taught = world->taught().q;
    targets = world->targets();
    q = world->start();
    measure();
  }

  /// What the sensors read at q (the world's, noise-free).
  void measure() {
    if (!world->measure_now(q, in.z, in.valid)) throw std::runtime_error("no true features");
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
