// The RoSta operating point the kernel benchmarks run at, and a periodic path of inputs
// around it (tasc-bench-kernel, tasc-bench-latency).
//
// As in the kernel tests (tests/kernel/kernel_fixture.hpp) and in `tasc run`: the
// workpiece is displaced from its model by a few mm / mrad (the true chi_uI), the
// pressed, aligned tool pose (a = 0 except a.z = -5 mm) is taught in that true world, and
// the taught sensor readings are the references. The robot then moves on a smooth
// closed path near the taught pose: every arm joint on a sine of amplitude `amplitude`
// rad (different phases), the cart by amplitude / 4 m and rad, so one period of `n`
// points moves every joint by about 2 pi amplitude / n per point (1e-4 rad, i.e.
// 0.1 rad/s at 1 kHz, with the defaults): the chi_f warm start is one cycle old and
// Newton iterates as it does in operation. The path is periodic, so cycling through it
// never jumps. The measurements are what the simulated sensors read at each point in the
// true world (noise-free), with their validity. The world is the one simulated world
// (tasc::sim::SimulatedWorld) with no random disturbance and the displacement below as
// its named chi_u offsets.
#pragma once

#include <rosta/rosta.hpp>
#include <tasc/sim/world.hpp>
#include <tasc/task_kernel.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace tasc::bench {

using Rosta = tasc::tasks::rosta::Task;
using RostaKernel = TaskKernel<Rosta>;

struct RostaPath {
  Rosta::VectorP P = Rosta::default_parameters();
  Rosta::VectorU u_nominal = RostaKernel::nominal_uncertainty();
  Rosta::VectorU u_true;  // the workpiece displaced
  Rosta::VectorQ q_taught;
  Rosta::VectorY targets;                    // taught sensor readings = references
  std::vector<RostaKernel::Inputs> inputs;   // chi_q and z (with validity) per point
  std::vector<Rosta::VectorF> features;      // chi_f resolved at each point under u_nominal
  int min_valid = Rosta::nz, max_valid = 0;  // valid measurements along the path
  int teach_iterations = 0;

  std::size_t size() const { return inputs.size(); }

  /// The kernel settings of the benchmarks: the defaults, plus (estimate) the workpiece
  /// subset chi_uI (6 states) for the reduced-order estimator.
  static RostaKernel::Settings settings(bool estimate) {
    RostaKernel::Settings s;
    s.estimate = estimate;
    if (estimate) {
      s.estimated_count = 6;
      for (int k = 0; k < 6; ++k) s.estimated[static_cast<std::size_t>(k)] = k;  // workpiece
    }
    return s;
  }

  /// A kernel started at the first point of the path, references at the taught targets.
  void start(RostaKernel& kernel) const {
    Rosta::VectorF f = features.front();
    if (!kernel.start(inputs.front().q, f, targets)) throw std::runtime_error("kernel start failed");
    kernel.references().set_target(targets);
  }
};

/// The benchmarks' world: the workpiece displaced by a few mm / mrad (named offsets of
/// chi_uI), no random disturbance, the robot at the taught pose (the path moves it).
inline sim::WorldSettings rosta_path_world() {
  sim::WorldSettings w;
  w.disturbance = 0;
  const double displacement[6] = {0.003, -0.002, 0.002, 0.002, -0.0015, 0.001};  // yaw pitch roll x y z
  for (int i = 0; i < 6; ++i)
    w.uncertainty[std::string(Rosta::info().uncertainty[static_cast<std::size_t>(i)].name)] = displacement[i];
  w.start_offset.assign(Rosta::nq, 0.0);
  w.context = "bench";
  return w;
}

inline RostaPath make_rosta_path(int n = 256, double amplitude = 4e-3) {
  RostaPath s;
  sim::SimulatedWorld<Rosta> world(rosta_path_world());
  s.u_true = world.true_uncertainty();
  s.q_taught = world.taught().q;
  s.teach_iterations = world.taught().iterations;
  s.targets = world.targets();

  FeatureResolver<Rosta> resolver;
  Rosta::VectorF f = Rosta::VectorF::Zero();
  s.inputs.resize(static_cast<std::size_t>(n));
  s.features.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double phase = 2.0 * std::numbers::pi * k / n;
    RostaKernel::Inputs& in = s.inputs[static_cast<std::size_t>(k)];
    in.q = s.q_taught;
    for (int i = 0; i < 6; ++i) in.q[i] += amplitude * std::sin(phase + 1.1 * i);
    for (int i = 6; i < 9; ++i) in.q[i] += 0.25 * amplitude * std::sin(phase + 0.7 * i);
    if (!world.measure_now(in.q, in.z, in.valid)) throw std::runtime_error("no true features on the path");
    int valid = 0;
    for (bool v : in.valid) valid += v ? 1 : 0;
    s.min_valid = std::min(s.min_valid, valid);
    s.max_valid = std::max(s.max_valid, valid);
    if (k == 0 && !Rosta::features_direct(s.P, in.q, s.u_nominal, f))
      throw std::runtime_error("features_direct failed at the first point of the path");
    if (!resolver.resolve(s.P, in.q, s.u_nominal, f).converged)
      throw std::runtime_error("chi_f does not resolve on the path");
    s.features[static_cast<std::size_t>(k)] = f;
  }
  return s;
}

}  // namespace tasc::bench
