// tasc-bench-kernel: what one control cycle of the RoSta task costs, TaskKernel<Rosta>::step
// and its stages, against the ways a user would otherwise compute it, side by side in one
// run of one binary:
//
//   stages    BM_Resolve (chi_f by Newton, warm-started), BM_EstimatorUpdate (EKF on the
//             workpiece, 6 states), BM_JacobiansAndLinearize (L, F, A and B),
//             BM_ControllerSolve (11 outputs x 8 actuators, weighted damped least squares)
//   cycle     BM_Step (TaskKernel::step, no estimator: the default Settings),
//             BM_StepWithEstimator (workpiece estimator on)
//   baselines BM_FiniteDifferencesStep (the same step with every Jacobian by central
//             differences of the generated value code: the seed's method),
//             BM_KdlSvdCycle (Orocos KDL chain Jacobians + dynamic-size Eigen + JacobiSVD:
//             the iTaSC way), BM_DynamicSizeStep (tasc's own cycle with Eigen::MatrixXd)
//
// Goals (judged on the median real times of one run): step vs finite differences >= 20x
// faster, vs KDL+SVD >= 2x; the step median <= 5 us; and, from a separate manual loop of
// 200000 cycles timed one by one with clock_gettime (Google Benchmark has no percentiles),
// p99.9 <= 3x the median. The exit code is 0 whether or not the goals are met, non-zero
// only if something failed to run.
//
// Extra options (besides every --benchmark_* flag):
//   --json FILE     also write the results as JSON (or TASC_BENCH_JSON=FILE)
//   --cycles N      cycles of each manual percentile loop (default 200000; 0: skip)
//   --cpu N         CPU the SCHED_FIFO percentile loop is pinned to (default: the last)
//
// See bench/README.md for what each case measures and the latest numbers.
#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "cycle_timing.hpp"
#include "dynamic_kernel.hpp"
#include "fd_task.hpp"
#include "rosta_scene.hpp"

#include <tasc/realtime/allocation_counter.hpp>
#if TASC_BENCH_HAVE_KDL
#include "kdl_cycle.hpp"
#endif

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

namespace {

using namespace tasc;
using namespace tasc::bench;

using FdRosta = FiniteDifferenceTask<Rosta>;
using FdKernel = TaskKernel<FdRosta>;
using VectorA = RostaKernel::VectorA;

// TaskKernel<FdRosta>::Settings has the same fields as TaskKernel<Rosta>::Settings (the
// types differ only by the template argument).
FdKernel::Settings fd_settings(const RostaKernel::Settings& s) {
  FdKernel::Settings o;
  o.gain = s.gain;
  o.output_weight = s.output_weight;
  o.actuator_weight = s.actuator_weight;
  o.max_velocity = s.max_velocity;
  o.max_acceleration = s.max_acceleration;
  o.measurement_limit = s.measurement_limit;
  o.resolution = s.resolution;
  o.controller.singular_threshold = s.controller.singular_threshold;
  o.controller.max_damping = s.controller.max_damping;
  o.controller.rank_tolerance = s.controller.rank_tolerance;
  o.estimate = s.estimate;
  o.estimated = s.estimated;
  o.estimated_count = s.estimated_count;
  o.estimator.initial_std = s.estimator.initial_std;
  o.estimator.process_std = s.estimator.process_std;
  o.estimator.measurement_std = s.estimator.measurement_std;
  o.estimator.gate = s.estimator.gate;
  return o;
}

constexpr double kDt = 1e-3;      // 1 kHz
constexpr int kPathPoints = 256;  // one period of the robot's path (power of two)
constexpr int kSamplePoints = 8;  // prepared controllers / estimator inputs (power of two)
static_assert((kPathPoints & (kPathPoints - 1)) == 0 && (kSamplePoints & (kSamplePoints - 1)) == 0);

// ------------------------------------------------------------------ the measured inputs

struct Context {
  RostaPath path = make_rosta_path(kPathPoints);
  // kSamplePoints points spread over the path, each with a controller whose loops are
  // factored and A, B linearized there (for the solve and the estimator stages).
  std::vector<int> sample_index;
  std::vector<TaskController<Rosta>> controllers;
  std::vector<Rosta::VectorY> rhs, weight;
  std::vector<FdKernel::Inputs> fd_inputs;  // the path again, as the FD kernel's input type
  Context() {
    for (const auto& in : path.inputs) fd_inputs.push_back({in.q, in.z, in.valid});
    Rosta::VectorL l;
    Rosta::LoopJacobians J;
    Rosta::OutputJacobians F;
    Rosta::VectorY y;
    controllers.resize(kSamplePoints);
    for (int j = 0; j < kSamplePoints; ++j) {
      const int k = j * (kPathPoints / kSamplePoints);
      sample_index.push_back(k);
      const auto& in = path.inputs[static_cast<std::size_t>(k)];
      const auto& f = path.features[static_cast<std::size_t>(k)];
      Rosta::loop_jacobians(path.P, in.q, f, path.u_nominal, l, J);
      if (!controllers[static_cast<std::size_t>(j)].factor_loops(J))
        throw std::runtime_error("singular loop");
      Rosta::output_jacobians(path.P, in.q, f, y, F);
      controllers[static_cast<std::size_t>(j)].linearize(F);
      Rosta::VectorY r, w;
      for (int i = 0; i < Rosta::ny; ++i) {
        const int m = Rosta::output_measurement[static_cast<std::size_t>(i)];
        const bool valid = in.valid[static_cast<std::size_t>(m)];
        w[i] = valid ? 1.0 : 0.0;
        r[i] = valid ? path.targets[i] - in.z[m] : 0.0;  // K_p = 1
      }
      rhs.push_back(r);
      weight.push_back(w);
    }
  }
};

const Context& context() {
  static const Context c;
  return c;
}

unsigned next(unsigned k, unsigned n) {
  return (k + 1) & (n - 1);
}

// ------------------------------------------------------------------------- the stages

void BM_Resolve(benchmark::State& state) {
  const Context& c = context();
  FeatureResolver<Rosta> resolver;
  Rosta::VectorF f = c.path.features.back();  // warm start: the previous point's solution
  unsigned k = 0;
  std::int64_t iterations = 0;
  for (auto _ : state) {
    const ResolutionResult r = resolver.resolve(c.path.P, c.path.inputs[k].q, c.path.u_nominal, f);
    k = next(k, kPathPoints);
    iterations += r.iterations;
    benchmark::DoNotOptimize(f.data());
    benchmark::DoNotOptimize(r);
    benchmark::ClobberMemory();
    if (!r.converged) {
      state.SkipWithError("chi_f did not converge");
      break;
    }
  }
  state.counters["newton_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}

void BM_EstimatorUpdate(benchmark::State& state) {
  const Context& c = context();
  ReducedOrderEstimator<Rosta> estimator;
  const auto settings = RostaPath::settings(true);
  estimator.configure(std::span<const int>(settings.estimated.data(), 6), settings.estimator);
  Rosta::VectorZ z_model;
  Rosta::MeasurementJacobians H;
  unsigned j = 0;
  std::int64_t used = 0;
  for (auto _ : state) {
    const int k = c.sample_index[j];
    const auto& in = c.path.inputs[static_cast<std::size_t>(k)];
    Rosta::VectorU u = c.path.u_nominal;
    estimator.predict(kDt);
    Rosta::measurement_jacobians(c.path.P, in.q, c.path.features[static_cast<std::size_t>(k)], z_model, H);
    const EstimatorUpdateInfo info =
        estimator.update(in.z, in.valid, z_model, H.df, c.controllers[j].Lf_inv_Lu(), u);
    estimator.commit();
    j = next(j, kSamplePoints);
    used += info.used;
    benchmark::DoNotOptimize(u.data());
    benchmark::DoNotOptimize(info);
    benchmark::ClobberMemory();
  }
  state.counters["measurements_used"] =
      benchmark::Counter(static_cast<double>(used), benchmark::Counter::kAvgIterations);
}

void BM_JacobiansAndLinearize(benchmark::State& state) {
  const Context& c = context();
  TaskController<Rosta> controller;
  Rosta::VectorL l;
  Rosta::LoopJacobians J;
  Rosta::OutputJacobians F;
  Rosta::VectorY y;
  unsigned k = 0;
  for (auto _ : state) {
    const auto& in = c.path.inputs[k];
    const auto& f = c.path.features[k];
    Rosta::loop_jacobians(c.path.P, in.q, f, c.path.u_nominal, l, J);
    const bool ok = controller.factor_loops(J);
    Rosta::output_jacobians(c.path.P, in.q, f, y, F);
    controller.linearize(F);
    k = next(k, kPathPoints);
    benchmark::DoNotOptimize(controller.A().data());
    benchmark::DoNotOptimize(controller.B().data());
    benchmark::ClobberMemory();
    if (!ok) {
      state.SkipWithError("singular loop");
      break;
    }
  }
}

void BM_ControllerSolve(benchmark::State& state) {
  Context& c = const_cast<Context&>(context());  // the solve uses each controller's workspace
  const VectorA wq = VectorA::Constant(1.0);
  VectorA cmd;
  unsigned j = 0;
  for (auto _ : state) {
    TaskController<Rosta>& ctl = c.controllers[j];
    ctl.update_actuation(c.path.P, c.path.inputs[static_cast<std::size_t>(c.sample_index[j])].q);
    const ControllerSolveInfo info = ctl.solve(c.rhs[j], c.weight[j], wq, cmd);
    j = next(j, kSamplePoints);
    benchmark::DoNotOptimize(cmd.data());
    benchmark::DoNotOptimize(info);
    benchmark::ClobberMemory();
  }
}

// -------------------------------------------------------------------- the full cycles

template <class Kernel>
void run_kernel(benchmark::State& state, Kernel& kernel, const std::vector<typename Kernel::Inputs>& inputs) {
  VectorA cmd;
  unsigned k = 0;
  std::int64_t iterations = 0;
  for (auto _ : state) {
    const auto r = kernel.step(inputs[k], kDt, cmd);
    k = next(k, kPathPoints);
    iterations += r.resolution.iterations;
    benchmark::DoNotOptimize(cmd.data());
    benchmark::DoNotOptimize(r);
    benchmark::ClobberMemory();
    if (r.faults) {
      state.SkipWithError("the cycle raised a fault");
      break;
    }
  }
  state.counters["newton_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}

void BM_Step(benchmark::State& state) {
  const Context& c = context();
  auto kernel = std::make_unique<RostaKernel>(RostaPath::settings(false));
  c.path.start(*kernel);
  run_kernel(state, *kernel, c.path.inputs);
}

void BM_StepWithEstimator(benchmark::State& state) {
  const Context& c = context();
  auto kernel = std::make_unique<RostaKernel>(RostaPath::settings(true));
  c.path.start(*kernel);
  run_kernel(state, *kernel, c.path.inputs);
}

void BM_FiniteDifferencesStep(benchmark::State& state) {
  const Context& c = context();
  auto kernel = std::make_unique<FdKernel>(fd_settings(RostaPath::settings(false)));
  Rosta::VectorF f = c.path.features.front();
  if (!kernel->start(c.path.inputs.front().q, f, c.path.targets)) {
    state.SkipWithError("start failed");
    return;
  }
  kernel->references().set_target(c.path.targets);
  run_kernel(state, *kernel, c.fd_inputs);
}

void BM_DynamicSizeStep(benchmark::State& state) {
  const Context& c = context();
  auto kernel = std::make_unique<DynamicKernel<Rosta>>(RostaPath::settings(false));
  if (!kernel->start(c.path.inputs.front().q, c.path.features.front(), c.path.targets)) {
    state.SkipWithError("start failed");
    return;
  }
  kernel->set_target(c.path.targets);
  VectorA cmd;
  unsigned k = 0;
  for (auto _ : state) {
    const std::uint32_t faults = kernel->step(c.path.inputs[k], kDt, cmd);
    k = next(k, kPathPoints);
    benchmark::DoNotOptimize(cmd.data());
    benchmark::DoNotOptimize(faults);
    benchmark::ClobberMemory();
    if (faults) {
      state.SkipWithError("the cycle raised a fault");
      break;
    }
  }
}

#if TASC_BENCH_HAVE_KDL
void BM_KdlSvdCycle(benchmark::State& state) {
  const Context& c = context();
  KdlCycle cycle(c.path.P, c.path.targets, RostaPath::settings(false));
  VectorA cmd;
  unsigned k = 0;
  for (auto _ : state) {
    const bool ok = cycle.step(c.path.inputs[k], cmd);
    k = next(k, kPathPoints);
    benchmark::DoNotOptimize(cmd.data());
    benchmark::DoNotOptimize(ok);
    benchmark::ClobberMemory();
    if (!ok) {
      state.SkipWithError("singular loop or non-finite command");
      break;
    }
  }
}
#endif

BENCHMARK(BM_Resolve)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_EstimatorUpdate)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_JacobiansAndLinearize)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_ControllerSolve)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_Step)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_StepWithEstimator)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_FiniteDifferencesStep)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
#if TASC_BENCH_HAVE_KDL
BENCHMARK(BM_KdlSvdCycle)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
#endif
BENCHMARK(BM_DynamicSizeStep)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);

const std::vector<std::string> kCaseOrder = {
    "BM_Resolve",        "BM_EstimatorUpdate",   "BM_JacobiansAndLinearize", "BM_ControllerSolve",
    "BM_Step",           "BM_StepWithEstimator", "BM_FiniteDifferencesStep", "BM_KdlSvdCycle",
    "BM_DynamicSizeStep"};

// ----------------------------------------------------------------------- self check
// Before timing: the path is usable, every cycle runs one path period without a fault,
// the baselines compute the same thing as the kernel, and who allocates.

struct SelfCheck {
  int teach_iterations = 0, min_valid = 0, max_valid = 0;
  bool cycles_ok = true;
  std::string failed;                 // which cycle faulted
  double fd_command_error = -1;       // max |cmd_fd - cmd| / max(1, |cmd|), one step from one state
  double dynamic_command_error = -1;  // the same for the dynamic-size kernel
  double kdl_A_error = -1;            // max |A_kdl - A| / max(1, |A|)
  double kdl_feature_error = -1;      // chi_f in closed form (KDL) vs the kernel's Newton
  double kdl_command_error = -1;      // the unlimited commands
  double step_allocations = -1, estimator_allocations = -1, fd_allocations = -1;  // per cycle
  double dynamic_allocations = -1, kdl_allocations = -1;
  bool ok() const {
    return cycles_ok && fd_command_error >= 0 && fd_command_error < 1e-5 && dynamic_command_error >= 0 &&
           dynamic_command_error < 1e-9 && step_allocations == 0 && estimator_allocations == 0 &&
           fd_allocations == 0 &&
#if TASC_BENCH_HAVE_KDL
           kdl_A_error >= 0 && kdl_A_error < 1e-8 && kdl_feature_error < 1e-8 && kdl_command_error < 1e-8 &&
#endif
           true;
  }
};

template <class A, class B>
double max_rel_error(const Eigen::MatrixBase<A>& x, const Eigen::MatrixBase<B>& reference) {
  return ((x - reference).array().abs() / reference.array().abs().max(1.0)).maxCoeff();
}

// Kernel settings without command limits, so that commands compare before limiting.
RostaKernel::Settings unlimited(bool estimate) {
  RostaKernel::Settings s = RostaPath::settings(estimate);
  s.max_velocity.setConstant(1e12);
  s.max_acceleration.setConstant(1e15);
  return s;
}

// Runs one path period (after one as warm-up) and returns the allocations per cycle.
template <class StepFunction>
double allocations_per_cycle(const RostaPath& path, StepFunction step, bool& ok) {
  for (int k = 0; k < kPathPoints; ++k) ok = step(path.inputs[static_cast<std::size_t>(k)]) && ok;
  tasc::realtime::AllocationGuard guard;
  for (int k = 0; k < kPathPoints; ++k) ok = step(path.inputs[static_cast<std::size_t>(k)]) && ok;
  return static_cast<double>(guard.allocations()) / kPathPoints;
}

SelfCheck self_check() {
  const Context& c = context();
  const RostaPath& path = c.path;
  SelfCheck s;
  s.teach_iterations = path.teach_iterations;
  s.min_valid = path.min_valid;
  s.max_valid = path.max_valid;
  VectorA cmd;
  const auto note = [&](bool ok, const char* what) {
    if (!ok && s.cycles_ok) s.failed = what;
    s.cycles_ok = s.cycles_ok && ok;
  };

  {  // allocations and faults over a path period, per cycle
    bool ok = true;
    RostaKernel k0(RostaPath::settings(false));
    path.start(k0);
    s.step_allocations = allocations_per_cycle(
        path, [&](const auto& in) { return k0.step(in, kDt, cmd).faults == 0; }, ok);
    note(ok, "BM_Step");
    RostaKernel k1(RostaPath::settings(true));
    path.start(k1);
    ok = true;
    s.estimator_allocations = allocations_per_cycle(
        path, [&](const auto& in) { return k1.step(in, kDt, cmd).faults == 0; }, ok);
    note(ok, "BM_StepWithEstimator");
    FdKernel k2(fd_settings(RostaPath::settings(false)));
    Rosta::VectorF f = path.features.front();
    ok = k2.start(path.inputs.front().q, f, path.targets);
    k2.references().set_target(path.targets);
    s.fd_allocations = allocations_per_cycle(
        path,
        [&](const auto& in) {
          return k2.step(FdKernel::Inputs{in.q, in.z, in.valid}, kDt, cmd).faults == 0;
        },
        ok);
    note(ok, "BM_FiniteDifferencesStep");
    DynamicKernel<Rosta> k3(RostaPath::settings(false));
    ok = k3.start(path.inputs.front().q, path.features.front(), path.targets);
    k3.set_target(path.targets);
    s.dynamic_allocations = allocations_per_cycle(
        path, [&](const auto& in) { return k3.step(in, kDt, cmd) == 0; }, ok);
    note(ok, "BM_DynamicSizeStep");
#if TASC_BENCH_HAVE_KDL
    KdlCycle k4(path.P, path.targets, RostaPath::settings(false));
    ok = true;
    s.kdl_allocations = allocations_per_cycle(
        path, [&](const auto& in) { return k4.step(in, cmd); }, ok);
    note(ok, "BM_KdlSvdCycle");
#endif
  }

  {  // the same step from the same state: exact vs finite differences vs dynamic size vs KDL
    const auto& in = path.inputs[1];
    RostaKernel exact(unlimited(false));
    path.start(exact);
    VectorA ce, cf, cd;
    note(exact.step(in, kDt, ce).faults == 0, "BM_Step (unlimited)");
    FdKernel fd(fd_settings(unlimited(false)));
    Rosta::VectorF f = path.features.front();
    fd.start(path.inputs.front().q, f, path.targets);
    fd.references().set_target(path.targets);
    note(fd.step(FdKernel::Inputs{in.q, in.z, in.valid}, kDt, cf).faults == 0,
         "BM_FiniteDifferencesStep (unlimited)");
    s.fd_command_error = max_rel_error(cf, ce);
    DynamicKernel<Rosta> dyn(unlimited(false));
    dyn.start(path.inputs.front().q, path.features.front(), path.targets);
    dyn.set_target(path.targets);
    note(dyn.step(in, kDt, cd) == 0, "BM_DynamicSizeStep (unlimited)");
    s.dynamic_command_error = max_rel_error(cd, ce);
#if TASC_BENCH_HAVE_KDL
    KdlCycle kdl(path.P, path.targets, RostaPath::settings(false));
    VectorA ck;
    note(kdl.step(in, ck), "BM_KdlSvdCycle (check)");
    s.kdl_A_error = max_rel_error(kdl.A(), exact.controller().A());
    s.kdl_command_error = max_rel_error(ck, ce);
    const Rosta::VectorF fk = kdl.features(), fe = exact.feature_estimate();
    double worst = 0;
    for (int i = 0; i < Rosta::nf; ++i) {
      const std::string_view name = Rosta::info().feature[static_cast<std::size_t>(i)].name;
      const bool angle = name.ends_with("yaw") || name.ends_with("pitch") || name.ends_with("roll");
      // Angles modulo 2 pi (d.roll is -pi at the aligned pose).
      const double d = angle ? std::remainder(fk[i] - fe[i], 2 * std::numbers::pi) : fk[i] - fe[i];
      worst = std::max(worst, std::abs(d));
    }
    s.kdl_feature_error = worst;
#endif
  }
  return s;
}

// -------------------------------------------------------------- the percentile loop

struct CycleStats {
  std::string label;
  Scheduling scheduling;
  Distribution d;
  Distribution timer;                               // back-to-back clock reads (the timer's own cost)
  std::array<std::int64_t, 8> newton_iterations{};  // cycles by Newton iterations (7: 7 or more)
  bool faults = false;
};

// `cycles` steps of a fresh kernel along the path, each timed with two clock reads into a
// preallocated array. With `realtime`, the loop runs under SCHED_FIFO pinned to `cpu`
// with locked memory (if granted), and sleeps 20 ms every 4000 cycles (80 to 130 ms) so
// that the kernel's real-time throttling (95% of each second) never stops it mid-cycle.
CycleStats measure_cycles(bool estimate, int cycles, bool realtime, int cpu, int ncpus) {
  const Context& c = context();
  CycleStats out;
  out.label =
      std::string(estimate ? "step with estimator" : "step") + (realtime ? ", real-time" : ", default");
  auto kernel = std::make_unique<RostaKernel>(RostaPath::settings(estimate));
  c.path.start(*kernel);
  std::vector<double> t(static_cast<std::size_t>(cycles)), timer(static_cast<std::size_t>(cycles / 10 + 1));
  std::vector<std::uint8_t> iterations(static_cast<std::size_t>(cycles));
  if (realtime) out.scheduling = request_realtime(80, cpu, true);
  VectorA cmd;
  unsigned k = 0;
  for (int i = 0; i < 2 * kPathPoints; ++i) {  // warm-up
    kernel->step(c.path.inputs[k], kDt, cmd);
    k = next(k, kPathPoints);
  }
  for (int i = 0; i < cycles; ++i) {
    if (realtime && i > 0 && i % 4000 == 0) {
      timespec pause{0, 20'000'000};
      nanosleep(&pause, nullptr);
    }
    const std::int64_t t0 = monotonic_ns();
    const auto r = kernel->step(c.path.inputs[k], kDt, cmd);
    const std::int64_t t1 = monotonic_ns();
    k = next(k, kPathPoints);
    benchmark::DoNotOptimize(cmd.data());
    t[static_cast<std::size_t>(i)] = static_cast<double>(t1 - t0);
    iterations[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(std::min(r.resolution.iterations, 7));
    out.faults = out.faults || r.faults != 0;
  }
  for (std::size_t i = 0; i < timer.size(); ++i) {
    const std::int64_t t0 = monotonic_ns();
    const std::int64_t t1 = monotonic_ns();
    timer[i] = static_cast<double>(t1 - t0);
  }
  if (realtime) release_realtime(out.scheduling, ncpus);
  for (std::uint8_t n : iterations) ++out.newton_iterations[n];
  out.d = summarize(t);
  out.timer = summarize(timer);
  return out;
}

// ------------------------------------------------------------ where a step's time goes
// The pieces of TaskKernel::step (no estimator), each timed alone over `calls` calls on the
// sample points under the same real-time scheduling as the percentile loop, and four
// what-ifs: cheaper ways to do the same piece that the kernel could adopt. The medians
// add up to an estimate, not a measured cycle.

struct Piece {
  const char* key;
  const char* label;
  bool what_if;
  double median_ns = -1;
};

struct Breakdown {
  Scheduling scheduling;
  std::vector<Piece> pieces;
  double get(std::string_view key) const {
    for (const Piece& p : pieces)
      if (key == p.key) return p.median_ns;
    return -1;
  }
};

template <class Body>
double time_piece(int calls, Body body) {
  std::vector<double> t(static_cast<std::size_t>(calls));
  for (int i = 0; i < 500; ++i) body(static_cast<unsigned>(i));
  for (int i = 0; i < calls; ++i) {
    const std::int64_t t0 = monotonic_ns();
    body(static_cast<unsigned>(i));
    const std::int64_t t1 = monotonic_ns();
    t[static_cast<std::size_t>(i)] = static_cast<double>(t1 - t0);
  }
  return summarize(t).median;
}

Breakdown measure_breakdown(int calls, int cpu, int ncpus) {
  Context& c = const_cast<Context&>(context());
  const RostaPath& path = c.path;
  Breakdown b;
  // Inputs of the pieces at the sample points.
  struct Point {
    Rosta::VectorL l;
    Rosta::LoopJacobians J;
    Rosta::OutputJacobians F;
    Rosta::VectorY y;
  };
  std::vector<Point> pts(kSamplePoints);
  for (int j = 0; j < kSamplePoints; ++j) {
    const int k = c.sample_index[static_cast<std::size_t>(j)];
    Point& p = pts[static_cast<std::size_t>(j)];
    Rosta::loop_jacobians(path.P, path.inputs[static_cast<std::size_t>(k)].q,
                          path.features[static_cast<std::size_t>(k)], path.u_nominal, p.l, p.J);
    Rosta::output_jacobians(path.P, path.inputs[static_cast<std::size_t>(k)].q,
                            path.features[static_cast<std::size_t>(k)], p.y, p.F);
  }
  const auto q_of = [&](unsigned i) -> const Rosta::VectorQ& {
    return path.inputs[static_cast<std::size_t>(c.sample_index[i & (kSamplePoints - 1)])].q;
  };
  const auto f_of = [&](unsigned i) -> const Rosta::VectorF& {
    return path.features[static_cast<std::size_t>(c.sample_index[i & (kSamplePoints - 1)])];
  };
  const auto pt = [&](unsigned i) -> Point& { return pts[i & (kSamplePoints - 1)]; };

  Rosta::VectorL l;
  Rosta::FeatureBlocks Lf;
  Rosta::LoopJacobians J;
  Rosta::OutputJacobians F;
  Rosta::VectorY y;
  Rosta::VectorF f = path.features.back();
  FeatureResolver<Rosta> resolver;
  TaskController<Rosta> controller;
  Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu;
  Eigen::Matrix<double, Rosta::nl, Rosta::nq> Xq;
  Eigen::Matrix<double, Rosta::ny, Rosta::nq> A;
  Eigen::Matrix<double, 8, 8> M;
  Eigen::Matrix<double, 8, 1> x, rhs8;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 8, 8>> eig;
  Eigen::LLT<Eigen::Matrix<double, 8, 8>> llt;
  std::vector<Eigen::Matrix<double, 8, 8>> normal(kSamplePoints);
  std::vector<Eigen::MatrixXd> weighted(kSamplePoints);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Rosta::ny, 8, Eigen::ComputeThinU | Eigen::ComputeThinV);
  for (int j = 0; j < kSamplePoints; ++j) {
    TaskController<Rosta>& ctl = c.controllers[static_cast<std::size_t>(j)];
    ctl.update_actuation(path.P, q_of(static_cast<unsigned>(j)));
    const Eigen::Matrix<double, Rosta::ny, 8> As = ctl.A() * ctl.S();
    normal[static_cast<std::size_t>(j)] = As.transpose() * As;
    weighted[static_cast<std::size_t>(j)] = As;
  }
  rhs8.setConstant(0.1);
  const VectorA wq = VectorA::Constant(1.0);
  VectorA cmd;
  auto kernel = std::make_unique<RostaKernel>(RostaPath::settings(false));
  path.start(*kernel);
  unsigned k = 0;

  b.scheduling = request_realtime(80, cpu, true);
  const auto add = [&](const char* key, const char* label, bool what_if, auto body) {
    b.pieces.push_back({key, label, what_if, time_piece(calls, body)});
  };
  add("step", "TaskKernel::step (no estimator)", false, [&](unsigned) {
    kernel->step(path.inputs[k], kDt, cmd);
    k = next(k, kPathPoints);
    benchmark::DoNotOptimize(cmd.data());
  });
  add("resolve", "  resolve chi_f (Newton, warm start)", false, [&](unsigned) {
    const auto r = resolver.resolve(path.P, path.inputs[k].q, path.u_nominal, f);
    k = next(k, kPathPoints);
    benchmark::DoNotOptimize(r);
  });
  add("feature_jacobians", "    of which: feature_jacobians, 1 call", false, [&](unsigned i) {
    Rosta::feature_jacobians(path.P, q_of(i), f_of(i), path.u_nominal, l, Lf);
    benchmark::DoNotOptimize(l.data());
  });
  add("loop_jacobians", "  loop_jacobians (l, L_q, L_f, L_u)", false, [&](unsigned i) {
    Rosta::loop_jacobians(path.P, q_of(i), f_of(i), path.u_nominal, l, J);
    benchmark::DoNotOptimize(J.Lu.data());
  });
  add("factor_loops", "  factor_loops: L_f^-1 [L_q L_u], 39 columns", false, [&](unsigned i) {
    const bool ok = controller.factor_loops(pt(i).J);
    benchmark::DoNotOptimize(ok);
  });
  add("output_jacobians", "  output_jacobians (F_q, F_f)", false, [&](unsigned i) {
    Rosta::output_jacobians(path.P, q_of(i), f_of(i), y, F);
    benchmark::DoNotOptimize(F.df.data());
  });
  add("linearize", "  linearize: A and B (11x30)", false, [&](unsigned i) {
    controller.linearize(pt(i).F);
    benchmark::DoNotOptimize(controller.A().data());
  });
  add("solve", "  update_actuation + solve", false, [&](unsigned i) {
    TaskController<Rosta>& ctl = c.controllers[i & (kSamplePoints - 1)];
    ctl.update_actuation(path.P, q_of(i));
    const auto info = ctl.solve(c.rhs[i & (kSamplePoints - 1)], c.weight[i & (kSamplePoints - 1)], wq, cmd);
    benchmark::DoNotOptimize(info);
  });
  add("eigen_8x8", "    of which: SelfAdjointEigenSolver 8x8", false, [&](unsigned i) {
    eig.compute(normal[i & (kSamplePoints - 1)]);
    benchmark::DoNotOptimize(eig.eigenvalues().data());
  });
  add("what_if_features_direct", "features_direct instead of Newton", true, [&](unsigned i) {
    Rosta::VectorF g = f_of(i);
    const bool ok = Rosta::features_direct(path.P, q_of(i), path.u_nominal, g);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(g.data());
  });
  add("what_if_factor_lq_only", "L_f^-1 L_q only (9 columns, no L_u)", true, [&](unsigned i) {
    const Rosta::LoopJacobians& Jp = pt(i).J;
    for (int b2 = 0; b2 < Rosta::nloops; ++b2) {
      lu.compute(Jp.Lf[static_cast<std::size_t>(b2)]);
      Xq.middleRows<6>(6 * b2).noalias() = lu.solve(Jp.Lq.middleRows<6>(6 * b2));
    }
    benchmark::DoNotOptimize(Xq.data());
  });
  add("what_if_a_only", "A only (no B)", true, [&](unsigned i) {
    A = pt(i).F.dq;
    A.noalias() -= pt(i).F.df * Xq;
    benchmark::DoNotOptimize(A.data());
  });
  add("what_if_llt_8x8", "LLT + solve of the damped 8x8 system", true, [&](unsigned i) {
    M = normal[i & (kSamplePoints - 1)];
    M.diagonal().array() += 1e-6;
    llt.compute(M);
    x = llt.solve(rhs8);
    benchmark::DoNotOptimize(x.data());
  });
  add("jacobi_svd_11x8", "  for comparison: KDL+SVD's JacobiSVD 11x8", false, [&](unsigned i) {
    svd.compute(weighted[i & (kSamplePoints - 1)]);
    benchmark::DoNotOptimize(svd.singularValues().data());
  });
  release_realtime(b.scheduling, ncpus);
  return b;
}

void print_distribution(const CycleStats& s) {
  std::printf("  %-30s %9.0f %9.0f %9.0f %9.0f %10.0f ns   p99.9/median %5.2fx   [%s]\n", s.label.c_str(),
              s.d.min, s.d.median, s.d.p99, s.d.p999, s.d.max, s.d.median > 0 ? s.d.p999 / s.d.median : -1.0,
              s.scheduling.describe().c_str());
}

void write_distribution_json(std::ostream& out, const Distribution& d) {
  out << "{\"n\": " << d.n << ", \"min\": " << json_number(d.min) << ", \"median\": " << json_number(d.median)
      << ", \"p99\": " << json_number(d.p99) << ", \"p99_9\": " << json_number(d.p999)
      << ", \"max\": " << json_number(d.max) << ", \"mean\": " << json_number(d.mean) << "}";
}

struct Goal {
  const char* key;
  const char* label;
  double value;
  double goal;
  bool at_most;
  const char* unit;
  bool measured() const { return value >= 0; }
  bool pass() const { return measured() && (at_most ? value <= goal : value >= goal); }
};

}  // namespace

int main(int argc, char** argv) {
  int cycles = 200000;
  int cpu = -1;
  BenchArgs args = parse_bench_args(
      argc, argv,
      "tasc-bench-kernel: the RoSta kernel cycle, its stages, and finite-difference, KDL+SVD and\n"
      "dynamic-size baselines\n"
      "  --json FILE   also write the results to FILE (or TASC_BENCH_JSON=FILE)\n"
      "  --cycles N    cycles of each manual percentile loop (default 200000; 0 skips them)\n"
      "  --cpu N       CPU for the SCHED_FIFO percentile loop (default: the last one)\n"
      "  defaults: --benchmark_repetitions=15 --benchmark_enable_random_interleaving=true\n"
      "            --benchmark_display_aggregates_only=true\n\n",
      [&](int& i, int n, char** v) {
        const std::string a = v[i];
        if ((a == "--cycles" || a == "--cpu") && i + 1 < n) {
          (a == "--cycles" ? cycles : cpu) = std::atoi(v[++i]);
          return true;
        }
        if (starts_with(a, "--cycles=")) return (cycles = std::atoi(a.c_str() + 9)), true;
        if (starts_with(a, "--cpu=")) return (cpu = std::atoi(a.c_str() + 6)), true;
        return false;
      });
  benchmark::Initialize(&args.argc, args.argv.data());
  if (benchmark::ReportUnrecognizedArguments(args.argc, args.argv.data())) return 1;

  const std::string cpu_name = cpu_model();
  const int ncpus = online_cpus();
  if (cpu < 0) cpu = ncpus - 1;
  const double load_start = load_average();

  SelfCheck check;
  try {
    check = self_check();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tasc-bench-kernel: set-up failed: %s\n", e.what());
    return 1;
  }
  std::printf(
      "self check: path (teaching %d iterations, %d..%d of %d measurements valid), cycles %s%s%s; "
      "finite differences vs exact command %.1e, dynamic size vs fixed %.1e",
      check.teach_iterations, check.min_valid, check.max_valid, Rosta::nz,
      check.cycles_ok ? "ok" : "FAULT in ", check.failed.c_str(), "", check.fd_command_error,
      check.dynamic_command_error);
#if TASC_BENCH_HAVE_KDL
  std::printf(", KDL vs kernel: A %.1e, chi_f %.1e, command %.1e", check.kdl_A_error, check.kdl_feature_error,
              check.kdl_command_error);
#else
  std::printf(", KDL baseline not built (orocos_kdl not found)");
#endif
  std::printf(
      "; heap allocations per cycle: step %g, with estimator %g, finite differences %g, dynamic size %g, "
      "KDL+SVD %g: %s\n",
      check.step_allocations, check.estimator_allocations, check.fd_allocations, check.dynamic_allocations,
      check.kdl_allocations, check.ok() ? "ok" : "WARNING");
  std::fflush(stdout);

  benchmark::AddCustomContext("task", Rosta::name);
  benchmark::AddCustomContext("cpu_model", cpu_name);
  benchmark::AddCustomContext("nproc", std::to_string(ncpus));
  MedianReporter reporter(kCaseOrder);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  // The percentile loops: default scheduling and real-time, without and with estimator.
  std::vector<CycleStats> loops;
  if (cycles > 0) {
    for (bool estimate : {false, true})
      for (bool realtime : {false, true})
        loops.push_back(measure_cycles(estimate, cycles, realtime, cpu, ncpus));
  }
  Breakdown breakdown;
  if (cycles > 0) breakdown = measure_breakdown(std::max(2000, cycles / 10), cpu, ncpus);
  const double load_end = load_average();

  std::vector<Ratio> ratios = {
      {"finite_differences_over_step", "finite differences / step", "BM_FiniteDifferencesStep", "BM_Step",
       20.0, false},
      {"kdl_svd_over_step", "KDL+SVD / step", "BM_KdlSvdCycle", "BM_Step", 2.0, false},
  };
  compute_ratios(reporter, ratios);
  std::vector<Ratio> info = {
      {"dynamic_size_over_step", "dynamic size / step", "BM_DynamicSizeStep", "BM_Step", 0, false},
      {"step_with_estimator_over_step", "with estimator / step", "BM_StepWithEstimator", "BM_Step", 0, false},
  };
  compute_ratios(reporter, info);
  double stage_sum = 0;
  for (const char* s : {"BM_Resolve", "BM_JacobiansAndLinearize", "BM_ControllerSolve"})
    stage_sum = reporter.median_ns(s) >= 0 && stage_sum >= 0 ? stage_sum + reporter.median_ns(s) : -1;

  // The percentile goal is judged on the real-time loop when SCHED_FIFO was granted (that
  // is how a control kernel runs), else on the default one; both are printed.
  const CycleStats* judged = nullptr;
  for (const CycleStats& s : loops)
    if (s.label.rfind("step,", 0) == 0 && (judged == nullptr || s.scheduling.fifo)) judged = &s;
  // The median goal ("on one core") likewise: the real-time loop's median is the cycle's cost
  // on a core that other processes cannot take away; Google Benchmark's median real time
  // (printed above) also holds the preemptions of a shared machine.
  const double step_median =
      judged && judged->scheduling.fifo ? judged->d.median : reporter.median_ns("BM_Step");
  std::vector<Goal> goals = {
      {"step_median_ns",
       judged && judged->scheduling.fifo ? "step median (real-time manual loop)"
                                         : "step median (Google Benchmark)",
       step_median, 5000, true, "ns"},
      {"step_p99_9_over_median", "step p99.9 / median (manual loop)",
       judged && judged->d.median > 0 ? judged->d.p999 / judged->d.median : -1, 3.0, true, "x"},
  };

  if (!reporter.empty()) {
    std::printf("\nreal time per call (%s, %d CPUs, %s, load average %.2f at the start, %.2f at the end):\n",
                Rosta::name, ncpus, cpu_name.c_str(), load_start, load_end);
    print_case_table(reporter, 31);
    std::printf("  %-31s %9.1f ns   (Resolve + JacobiansAndLinearize + ControllerSolve medians)\n",
                "sum of the stages, no estimator", stage_sum);
    std::printf("  %-31s %12.2f   (BM_Resolve), %.2f (BM_Step), %.2f (BM_StepWithEstimator)\n",
                "Newton iterations per cycle", reporter.counter("BM_Resolve", "newton_iterations"),
                reporter.counter("BM_Step", "newton_iterations"),
                reporter.counter("BM_StepWithEstimator", "newton_iterations"));
    std::printf("\n  %-31s %12s %12s\n", "ratio", "median", "fastest");
    for (const Ratio& r : ratios) print_ratio(r);
    for (const Ratio& r : info)
      if (r.measured())
        std::printf("  %-31s %11.2fx %11.2fx   (information)\n", r.label, r.value, r.value_min);
  }
  if (!loops.empty()) {
    std::printf(
        "\nper-cycle real time, %d cycles each along the path (clock_gettime pairs; timer cost %.0f ns):\n",
        cycles, loops.front().timer.median);
    std::printf("  %-30s %9s %9s %9s %9s %10s\n", "", "min", "median", "p99", "p99.9", "max");
    for (const CycleStats& s : loops) print_distribution(s);
    for (const CycleStats& s : loops) {
      std::printf("  Newton iterations, %-26s", (s.label + ":").c_str());
      for (int n = 0; n < 8; ++n)
        if (s.newton_iterations[static_cast<std::size_t>(n)])
          std::printf(" %d: %lld", n,
                      static_cast<long long>(s.newton_iterations[static_cast<std::size_t>(n)]));
      std::printf("%s\n", s.faults ? "  FAULTS" : "");
    }
  }
  double lean = -1;
  if (!breakdown.pieces.empty()) {
    std::printf("\nwhere a step's time goes (median of %d timed calls each; %s):\n",
                std::max(2000, cycles / 10), breakdown.scheduling.describe().c_str());
    for (const Piece& p : breakdown.pieces)
      if (!p.what_if) std::printf("  %-48s %9.0f ns\n", p.label, p.median_ns);
    const struct {
      const char* what_if;
      const char* replaces;
    } swaps[] = {{"what_if_features_direct", "resolve"},
                 {"what_if_factor_lq_only", "factor_loops"},
                 {"what_if_a_only", "linearize"},
                 {"what_if_llt_8x8", "eigen_8x8"}};
    std::printf("  what-if (cheaper ways to the same result without estimator)      cost      saves\n");
    lean = breakdown.get("step");
    for (const auto& w : swaps) {
      const double cost = breakdown.get(w.what_if), saved = breakdown.get(w.replaces) - cost;
      for (const Piece& p : breakdown.pieces)
        if (w.what_if == std::string_view(p.key))
          std::printf("  %-56s %9.0f ns %7.0f ns\n", p.label, cost, saved);
      lean -= saved;
    }
    std::printf("  %-56s %9.0f ns   (an estimate from the pieces, not a measured cycle)\n",
                "step with all four", lean);
  }
  std::printf("\ngoals:\n");
  for (const Ratio& r : ratios) print_ratio(r);
  for (const Goal& g : goals) {
    if (g.measured())
      std::printf("  %-38s %10.2f %s   goal %s %g %s: %s\n", g.label, g.value, g.unit,
                  g.at_most ? "<=" : ">=", g.goal, g.unit, g.pass() ? "PASS" : "MISS");
    else
      std::printf("  %-38s %10s\n", g.label, "n/a");
  }
  if (judged)
    std::printf("  (percentiles judged on: %s, %s)\n", judged->label.c_str(),
                judged->scheduling.describe().c_str());

  if (!args.json_path.empty()) {
    std::ofstream out(args.json_path);
    out << "{\n  \"task\": \"" << json_escape(Rosta::name) << "\",\n";
    out << "  \"context\": {\"nproc\": " << ncpus << ", \"cpu_model\": \"" << json_escape(cpu_name)
        << "\", \"repetitions\": " << reporter.repetitions()
        << ", \"load_average_start\": " << json_number(load_start)
        << ", \"load_average_end\": " << json_number(load_end)
        << ", \"kdl\": " << (TASC_BENCH_HAVE_KDL ? "true" : "false") << "},\n";
    out << "  \"self_check\": {\"ok\": " << (check.ok() ? "true" : "false")
        << ", \"fd_command_error\": " << json_number(check.fd_command_error)
        << ", \"dynamic_command_error\": " << json_number(check.dynamic_command_error)
        << ", \"kdl_A_error\": " << json_number(check.kdl_A_error)
        << ", \"kdl_feature_error\": " << json_number(check.kdl_feature_error)
        << ", \"kdl_command_error\": " << json_number(check.kdl_command_error)
        << ", \"allocations_per_cycle\": {\"step\": " << json_number(check.step_allocations)
        << ", \"step_with_estimator\": " << json_number(check.estimator_allocations)
        << ", \"finite_differences\": " << json_number(check.fd_allocations)
        << ", \"dynamic_size\": " << json_number(check.dynamic_allocations)
        << ", \"kdl_svd\": " << json_number(check.kdl_allocations) << "}},\n";
    write_case_json(out, reporter);
    out << "  \"newton_iterations_per_cycle\": {\"BM_Resolve\": "
        << json_number(reporter.counter("BM_Resolve", "newton_iterations"))
        << ", \"BM_Step\": " << json_number(reporter.counter("BM_Step", "newton_iterations"))
        << ", \"BM_StepWithEstimator\": "
        << json_number(reporter.counter("BM_StepWithEstimator", "newton_iterations")) << "},\n";
    out << "  \"cycle_distributions_ns\": [";
    bool first = true;
    for (const CycleStats& s : loops) {
      out << (first ? "\n" : ",\n") << "    {\"label\": \"" << json_escape(s.label)
          << "\", \"scheduling\": \"" << json_escape(s.scheduling.describe())
          << "\", \"fifo\": " << (s.scheduling.fifo ? "true" : "false")
          << ", \"faults\": " << (s.faults ? "true" : "false") << ", \"time\": ";
      write_distribution_json(out, s.d);
      out << ", \"timer\": ";
      write_distribution_json(out, s.timer);
      out << "}";
      first = false;
    }
    out << "\n  ],\n  \"breakdown_ns\": {\"scheduling\": \"" << json_escape(breakdown.scheduling.describe())
        << "\"";
    for (const Piece& p : breakdown.pieces) out << ", \"" << p.key << "\": " << json_number(p.median_ns);
    out << ", \"step_estimate_with_what_ifs\": " << json_number(lean) << "},\n";
    write_ratios_json(out, ratios);
    out << ",\n  \"information_ratios\": {";
    first = true;
    for (const Ratio& r : info) {
      out << (first ? "\n" : ",\n") << "    \"" << r.key << "\": {\"value\": " << json_number(r.value)
          << ", \"value_from_min\": " << json_number(r.value_min) << "}";
      first = false;
    }
    out << "\n  },\n  \"stage_sum_ns\": " << json_number(stage_sum);
    out << ",\n  \"goals\": {";
    first = true;
    for (const Goal& g : goals) {
      out << (first ? "\n" : ",\n") << "    \"" << g.key << "\": {\"value\": " << json_number(g.value)
          << ", \"" << (g.at_most ? "goal_max" : "goal_min") << "\": " << json_number(g.goal)
          << ", \"pass\": " << (g.measured() ? (g.pass() ? "true" : "false") : "null") << "}";
      first = false;
    }
    for (const Ratio& r : ratios) {
      out << ",\n    \"" << r.key << "\": {\"value\": " << json_number(r.value)
          << ", \"goal_min\": " << json_number(r.goal)
          << ", \"pass\": " << (r.measured() ? (r.pass() ? "true" : "false") : "null") << "}";
    }
    out << "\n  }\n}\n";
    if (!out) {
      std::fprintf(stderr, "tasc-bench-kernel: cannot write %s\n", args.json_path.c_str());
      return 1;
    }
    std::printf("wrote %s\n", args.json_path.c_str());
  }
  bool loop_faults = false;
  for (const CycleStats& s : loops) loop_faults = loop_faults || s.faults;
  return reporter.any_error() || loop_faults ? 1 : 0;
}
