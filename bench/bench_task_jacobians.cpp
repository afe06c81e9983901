// tasc-bench-task: what the code the task compiler generates costs for the RoSta task,
// measured side by side in one run:
//   * the values (l, y, z) against the same values from the generator as it was before the
//     fast generator (bench/baseline, compiled in)       goal: baseline values / values >= 2x
//   * values and exact Jacobians against the values     goal: Jacobians / values <= 1.5x
//   * central finite differences of the generated value code, the alternative to
//     compiling Jacobians at all                        goal: finite differences / Jacobians >= 20x
//
// After the Google Benchmark cases have run (15 repetitions, randomly interleaved, unless
// the command line says otherwise) the median real time of each case and the two ratios
// are printed with PASS/MISS against the goals. Benchmarks are not tests: the exit code is
// 0 whether the goals are met or not, and non-zero only if a case failed to run.
//
// Extra options (besides every --benchmark_* flag):
//   --json FILE  (or the environment variable TASC_BENCH_JSON=FILE) also writes the medians
//                and ratios to FILE as a small JSON object, for scripts that collect results.
//
// See bench/README.md for what each case measures and the latest numbers.
#include <benchmark/benchmark.h>

#include <rosta/rosta.hpp>

#include "baseline/rosta_baseline.hpp"

#include <tasc/realtime/allocation_counter.hpp>
#include "bench_support.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

namespace {

using Task = tasc::tasks::rosta::Task;
/// Today's generator's output before the fast generator, same task (bench/baseline/README.md).
using Baseline = tasc::bench::rosta_baseline::Task;
static_assert(std::is_same_v<Task::VectorL, Baseline::VectorL> &&
                  std::is_same_v<Task::VectorU, Baseline::VectorU>,
              "the baseline is the same task: same sizes");

constexpr int kVariants = 16;  // the measured inputs cycle through these (power of two)
static_assert((kVariants & (kVariants - 1)) == 0);

// Central-difference step, scaled by max(1, |x|) (as in tasc task check).
constexpr double kStep = 1e-5;

struct Inputs {
  Task::VectorQ q;
  Task::VectorF f;
  Task::VectorU u;
};

struct Values {
  Task::VectorL l;
  Task::VectorY y;
  Task::VectorZ z;
};

// Everything the exact path produces. The Jacobian containers are built (and zeroed)
// once, outside the measured loop, as a real-time caller would: the generated code writes
// only the structurally non-zero entries, every time.
struct Exact {
  Values v;
  Task::LoopJacobians J;
  Task::OutputJacobians F;
  Task::MeasurementJacobians H;
};

// The same blocks by finite differences, in fixed-size matrices of the same shapes.
struct FiniteDifferences {
  Values v;
  Eigen::Matrix<double, Task::nl, Task::nq> Lq;
  Task::FeatureBlocks Lf;
  Eigen::Matrix<double, Task::nl, Task::nu> Lu;
  Eigen::Matrix<double, Task::ny, Task::nq> Fq;
  Eigen::Matrix<double, Task::ny, Task::nf> Ff;
  Eigen::Matrix<double, Task::nz, Task::nq> Hq;
  Eigen::Matrix<double, Task::nz, Task::nf> Hf;
};

// ----------------------------------------------------------------- the measured bodies

template <class T = Task>
void values(const Task::VectorP& P, const Inputs& x, Values& v) {
  T::loop_constraints(P, x.q, x.f, x.u, v.l);
  T::outputs(P, x.q, x.f, v.y);
  T::measurements(P, x.q, x.f, v.z);
}

template <class T = Task>
void values_and_jacobians(const Task::VectorP& P, const Inputs& x, Exact& e) {
  T::loop_jacobians(P, x.q, x.f, x.u, e.v.l, e.J);
  T::output_jacobians(P, x.q, x.f, e.v.y, e.F);
  T::measurement_jacobians(P, x.q, x.f, e.v.z, e.H);
}

/// As values_and_jacobians without L_u (loop_jacobians_qf: the kernel's path when it does
/// not estimate).
void values_and_jacobians_qf(const Task::VectorP& P, const Inputs& x, Exact& e) {
  Task::loop_jacobians_qf(P, x.q, x.f, x.u, e.v.l, e.J);
  Task::output_jacobians(P, x.q, x.f, e.v.y, e.F);
  Task::measurement_jacobians(P, x.q, x.f, e.v.z, e.H);
}

// Values, then every column of L_q, L_f, L_u, F_q, F_f, H_q, H_f by central differences of
// the generated value code: 1 + 2 * (9 + 24 + 30) = 127 loop_constraints calls and
// 1 + 2 * (9 + 24) = 67 calls each of outputs and measurements (y and z do not take u).
// L_f keeps only its diagonal 6x6 blocks; loop_constraints evaluates all four loops anyway.
void finite_differences(const Task::VectorP& P, const Inputs& x0, FiniteDifferences& d) {
  values(P, x0, d.v);
  Inputs x = x0;
  Values plus, minus;
  for (int j = 0; j < Task::nq; ++j) {
    const double c = x.q[j], h = kStep * std::max(1.0, std::abs(c));
    x.q[j] = c + h;
    values(P, x, plus);
    x.q[j] = c - h;
    values(P, x, minus);
    x.q[j] = c;
    const double s = 1.0 / (2.0 * h);
    d.Lq.col(j) = (plus.l - minus.l) * s;
    d.Fq.col(j) = (plus.y - minus.y) * s;
    d.Hq.col(j) = (plus.z - minus.z) * s;
  }
  for (int j = 0; j < Task::nf; ++j) {
    const double c = x.f[j], h = kStep * std::max(1.0, std::abs(c));
    x.f[j] = c + h;
    values(P, x, plus);
    x.f[j] = c - h;
    values(P, x, minus);
    x.f[j] = c;
    const double s = 1.0 / (2.0 * h);
    const int loop = j / 6;
    d.Lf[loop].col(j % 6) = (plus.l - minus.l).segment<6>(6 * loop) * s;
    d.Ff.col(j) = (plus.y - minus.y) * s;
    d.Hf.col(j) = (plus.z - minus.z) * s;
  }
  for (int j = 0; j < Task::nu; ++j) {
    const double c = x.u[j], h = kStep * std::max(1.0, std::abs(c));
    x.u[j] = c + h;
    Task::loop_constraints(P, x.q, x.f, x.u, plus.l);
    x.u[j] = c - h;
    Task::loop_constraints(P, x.q, x.f, x.u, minus.l);
    x.u[j] = c;
    d.Lu.col(j) = (plus.l - minus.l) * (1.0 / (2.0 * h));
  }
}

// ------------------------------------------------------------ the measured configuration

// Fixed pseudo-random numbers in [-1, 1] (splitmix64), so every run measures the same inputs.
struct Random {
  std::uint64_t state;
  double operator()() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
  }
};

struct Setup {
  Task::VectorP P;
  Inputs base;                  // the configuration of the self check
  double closure_residual = 0;  // |l| at chi_f = features_direct(), before perturbing it
  bool direct_ok = false;
  std::array<Inputs, kVariants> variants;  // base plus tiny per-variant offsets
};

// A realistic point of a Newton iteration on chi_f: the nominal robot configuration moved by
// up to +-0.01 rad / m (so that no joint sits at exactly 0 or another special value), small
// calibration errors u (+-5 mm / +-5 mrad), chi_f resolved directly from the true chain and
// then moved off the closed loop by up to 1 mm / 1 mrad (so l is small but not zero).
Setup make_setup() {
  Setup s;
  Random rnd{0x7a5cu};
  const tasc::TaskInfo& info = Task::info();
  s.P = Task::default_parameters();
  for (int i = 0; i < Task::nq; ++i) s.base.q[i] = info.robot[i].nominal + 1e-2 * rnd();
  for (int i = 0; i < Task::nu; ++i) s.base.u[i] = info.uncertainty[i].nominal + 5e-3 * rnd();
  for (int i = 0; i < Task::nf; ++i) s.base.f[i] = info.feature[i].nominal;
  s.direct_ok = Task::features_direct(s.P, s.base.q, s.base.u, s.base.f);
  Task::VectorL l;
  Task::loop_constraints(s.P, s.base.q, s.base.f, s.base.u, l);
  s.closure_residual = l.norm();
  for (int i = 0; i < Task::nf; ++i) s.base.f[i] += 1e-3 * rnd();
  s.variants[0] = s.base;
  for (int k = 1; k < kVariants; ++k) {
    Inputs& x = s.variants[k];
    x = s.base;
    for (int i = 0; i < Task::nq; ++i) x.q[i] += 1e-6 * rnd();
    for (int i = 0; i < Task::nf; ++i) x.f[i] += 1e-6 * rnd();
    for (int i = 0; i < Task::nu; ++i) x.u[i] += 1e-6 * rnd();
  }
  return s;
}

const Setup& setup() {
  static const Setup s = make_setup();
  return s;
}

// ------------------------------------------------------------------------- the cases
// Each iteration takes the next input variant (so no work is loop-invariant) and makes its
// results observable (DoNotOptimize on the outputs, then ClobberMemory).

template <class T>
void values_case(benchmark::State& state) {
  const Setup& s = setup();
  Values v;
  unsigned k = 0;
  for (auto _ : state) {
    values<T>(s.P, s.variants[k], v);
    k = (k + 1) & (kVariants - 1);
    benchmark::DoNotOptimize(v.l.data());
    benchmark::DoNotOptimize(v.y.data());
    benchmark::DoNotOptimize(v.z.data());
    benchmark::ClobberMemory();
  }
}

template <void (*Body)(const Task::VectorP&, const Inputs&, Exact&)>
void jacobians_case(benchmark::State& state) {
  const Setup& s = setup();
  Exact e;
  unsigned k = 0;
  for (auto _ : state) {
    Body(s.P, s.variants[k], e);
    k = (k + 1) & (kVariants - 1);
    benchmark::DoNotOptimize(e.v.l.data());
    benchmark::DoNotOptimize(e.v.y.data());
    benchmark::DoNotOptimize(e.v.z.data());
    benchmark::DoNotOptimize(e.J.Lq.data());
    benchmark::DoNotOptimize(e.J.Lf.data());
    benchmark::DoNotOptimize(e.J.Lu.data());
    benchmark::DoNotOptimize(e.F.dq.data());
    benchmark::DoNotOptimize(e.F.df.data());
    benchmark::DoNotOptimize(e.H.dq.data());
    benchmark::DoNotOptimize(e.H.df.data());
    benchmark::ClobberMemory();
  }
}

void BM_Values(benchmark::State& state) {
  values_case<Task>(state);
}
void BM_ValuesBaseline(benchmark::State& state) {
  values_case<Baseline>(state);
}
void BM_ValuesAndJacobians(benchmark::State& state) {
  jacobians_case<values_and_jacobians<Task>>(state);
}
void BM_ValuesAndJacobiansBaseline(benchmark::State& state) {
  jacobians_case<values_and_jacobians<Baseline>>(state);
}
void BM_ValuesAndJacobiansQf(benchmark::State& state) {
  jacobians_case<values_and_jacobians_qf>(state);
}

void BM_FiniteDifferences(benchmark::State& state) {
  const Setup& s = setup();
  FiniteDifferences d;
  unsigned k = 0;
  for (auto _ : state) {
    finite_differences(s.P, s.variants[k], d);
    k = (k + 1) & (kVariants - 1);
    benchmark::DoNotOptimize(d.v.l.data());
    benchmark::DoNotOptimize(d.Lq.data());
    benchmark::DoNotOptimize(d.Lf.data());
    benchmark::DoNotOptimize(d.Lu.data());
    benchmark::DoNotOptimize(d.Fq.data());
    benchmark::DoNotOptimize(d.Ff.data());
    benchmark::DoNotOptimize(d.Hq.data());
    benchmark::DoNotOptimize(d.Hf.data());
    benchmark::ClobberMemory();
  }
}

void BM_FeatureJacobians(benchmark::State& state) {
  const Setup& s = setup();
  Task::VectorL l;
  Task::FeatureBlocks Lf;
  for (auto& b : Lf) b.setZero();
  unsigned k = 0;
  for (auto _ : state) {
    const Inputs& x = s.variants[k];
    Task::feature_jacobians(s.P, x.q, x.f, x.u, l, Lf);
    k = (k + 1) & (kVariants - 1);
    benchmark::DoNotOptimize(l.data());
    benchmark::DoNotOptimize(Lf.data());
    benchmark::ClobberMemory();
  }
}

void BM_FeaturesDirect(benchmark::State& state) {
  const Setup& s = setup();
  Task::VectorF f = s.base.f;
  unsigned k = 0;
  for (auto _ : state) {
    const Inputs& x = s.variants[k];
    bool ok = Task::features_direct(s.P, x.q, x.u, f);
    k = (k + 1) & (kVariants - 1);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
}

using tasc::bench::fastest;

BENCHMARK(BM_Values)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_ValuesBaseline)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_ValuesAndJacobians)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_ValuesAndJacobiansBaseline)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_ValuesAndJacobiansQf)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_FiniteDifferences)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_FeatureJacobians)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_FeaturesDirect)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);

// ----------------------------------------------------------------------- self check
// Before timing anything: the exact and the finite-difference paths compute the same
// blocks, the measured bodies do not allocate, and features_direct closes the loops.

struct SelfCheck {
  bool direct_ok = false;
  double closure_residual = 0;
  double max_rel_error = 0;  // exact vs finite differences, worst entry of any block
  std::string worst_block;
  double feature_jacobians_mismatch = 0;  // feature_jacobians vs loop_jacobians' L_f
  double baseline_mismatch = 0;           // this generator vs the baseline's, worst rel. entry
  double qf_mismatch = 0;                 // loop_jacobians_qf vs loop_jacobians (l, L_q, L_f)
  std::uint64_t allocations = 0;          // in one call of each measured body
  bool heap_guard_works = false;          // the counter saw a deliberate allocation
  bool ok() const {
    return direct_ok && closure_residual < 1e-9 && max_rel_error < 1e-5 && feature_jacobians_mismatch == 0 &&
           baseline_mismatch < 1e-9 && qf_mismatch == 0 && allocations == 0 && heap_guard_works;
  }
};

template <class A, class B>
double max_rel_error(const Eigen::MatrixBase<A>& exact, const Eigen::MatrixBase<B>& fd) {
  return ((exact - fd).array().abs() / fd.array().abs().max(1.0)).maxCoeff();
}

SelfCheck self_check() {
  const Setup& s = setup();
  SelfCheck c;
  c.direct_ok = s.direct_ok;
  c.closure_residual = s.closure_residual;

  Exact e, eb, eq;
  FiniteDifferences d;
  Values v, vb;
  Task::VectorL l;
  Task::FeatureBlocks Lf;
  for (auto& b : Lf) b.setZero();
  Task::VectorF f = s.base.f;
  tasc::realtime::AllocationGuard guard;  // this thread's heap traffic from here on
  values(s.P, s.base, v);
  values_and_jacobians(s.P, s.base, e);
  values_and_jacobians_qf(s.P, s.base, eq);
  values<Baseline>(s.P, s.base, vb);
  values_and_jacobians<Baseline>(s.P, s.base, eb);
  finite_differences(s.P, s.base, d);
  Task::feature_jacobians(s.P, s.base.q, s.base.f, s.base.u, l, Lf);
  const bool ok = Task::features_direct(s.P, s.base.q, s.base.u, f);
  c.allocations = static_cast<std::uint64_t>(guard.allocations());
  {  // positive control: the counter does see allocations
    int* p = new int(1);
    benchmark::DoNotOptimize(p);
    delete p;
    c.heap_guard_works = static_cast<std::uint64_t>(guard.allocations()) > c.allocations;
  }
  c.direct_ok = c.direct_ok && ok;

  auto note = [&](const char* block, double err) {
    if (err > c.max_rel_error || c.worst_block.empty()) {
      c.max_rel_error = std::max(c.max_rel_error, err);
      c.worst_block = block;
    }
  };
  note("Lq", max_rel_error(e.J.Lq, d.Lq));
  for (int i = 0; i < Task::nloops; ++i) note("Lf", max_rel_error(e.J.Lf[i], d.Lf[i]));
  note("Lu", max_rel_error(e.J.Lu, d.Lu));
  note("Fq", max_rel_error(e.F.dq, d.Fq));
  note("Ff", max_rel_error(e.F.df, d.Ff));
  note("Hq", max_rel_error(e.H.dq, d.Hq));
  note("Hf", max_rel_error(e.H.df, d.Hf));
  note("l", max_rel_error(e.v.l, v.l));
  note("y", max_rel_error(e.v.y, v.y));
  note("z", max_rel_error(e.v.z, v.z));
  for (int i = 0; i < Task::nloops; ++i)
    c.feature_jacobians_mismatch =
        std::max(c.feature_jacobians_mismatch, (Lf[i] - e.J.Lf[i]).cwiseAbs().maxCoeff());
  c.feature_jacobians_mismatch = std::max(c.feature_jacobians_mismatch, (l - e.v.l).cwiseAbs().maxCoeff());
  c.baseline_mismatch =
      std::max({max_rel_error(v.l, vb.l), max_rel_error(v.y, vb.y), max_rel_error(v.z, vb.z),
                max_rel_error(e.J.Lq, eb.J.Lq), max_rel_error(e.J.Lu, eb.J.Lu),
                max_rel_error(e.F.dq, eb.F.dq), max_rel_error(e.H.df, eb.H.df)});
  for (int i = 0; i < Task::nloops; ++i)
    c.baseline_mismatch = std::max(c.baseline_mismatch, max_rel_error(e.J.Lf[i], eb.J.Lf[i]));
  c.qf_mismatch = std::max((eq.v.l - e.v.l).cwiseAbs().maxCoeff(), (eq.J.Lq - e.J.Lq).cwiseAbs().maxCoeff());
  for (int i = 0; i < Task::nloops; ++i)
    c.qf_mismatch = std::max(c.qf_mismatch, (eq.J.Lf[i] - e.J.Lf[i]).cwiseAbs().maxCoeff());
  return c;
}

// -------------------------------------------------------------- reporting and main

constexpr const char* kCaseOrder[] = {"BM_Values",
                                      "BM_ValuesBaseline",
                                      "BM_ValuesAndJacobians",
                                      "BM_ValuesAndJacobiansBaseline",
                                      "BM_ValuesAndJacobiansQf",
                                      "BM_FiniteDifferences",
                                      "BM_FeatureJacobians",
                                      "BM_FeaturesDirect"};

}  // namespace

int main(int argc, char** argv) {
  using namespace tasc::bench;
  // Our own options first; everything else goes to Google Benchmark.
  BenchArgs args = parse_bench_args(
      argc, argv,
      "tasc-bench-task: exact Jacobians of the compiled RoSta task vs values and finite differences\n"
      "  --json FILE   also write medians and ratios to FILE (or TASC_BENCH_JSON=FILE)\n"
      "  defaults: --benchmark_repetitions=15 --benchmark_enable_random_interleaving=true\n"
      "            --benchmark_display_aggregates_only=true\n\n");
  const std::string& json_path = args.json_path;
  benchmark::Initialize(&args.argc, args.argv.data());
  if (benchmark::ReportUnrecognizedArguments(args.argc, args.argv.data())) return 1;

  const SelfCheck check = self_check();
  std::printf(
      "self check: features_direct %s, |l| at chi_f_direct %.2e, exact vs finite differences "
      "max rel error %.2e (%s), feature_jacobians vs loop_jacobians %.2e, vs the baseline generator "
      "%.2e, loop_jacobians_qf vs loop_jacobians %.2e, heap allocations %llu%s: %s\n",
      check.direct_ok ? "ok" : "FAILED", check.closure_residual, check.max_rel_error,
      check.worst_block.c_str(), check.feature_jacobians_mismatch, check.baseline_mismatch, check.qf_mismatch,
      static_cast<unsigned long long>(check.allocations),
      check.heap_guard_works ? "" : " (counter not working)", check.ok() ? "ok" : "WARNING");
  std::fflush(stdout);

  const std::string cpu = cpu_model();
  const int cpus = online_cpus();
  const double load_start = load_average();
  benchmark::AddCustomContext("task", Task::name);
  benchmark::AddCustomContext("cpu_model", cpu);
  benchmark::AddCustomContext("nproc", std::to_string(cpus));

  MedianReporter reporter({std::begin(kCaseOrder), std::end(kCaseOrder)});
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  const double load_end = load_average();

  std::vector<Ratio> ratios = {
      {"values_baseline_over_values", "values_baseline / values", "BM_ValuesBaseline", "BM_Values", 2.0,
       false},
      {"jacobians_over_values", "Jacobians / values", "BM_ValuesAndJacobians", "BM_Values", 1.5, true},
      {"finite_differences_over_jacobians", "finite differences / Jacobians", "BM_FiniteDifferences",
       "BM_ValuesAndJacobians", 20.0, false},
  };
  compute_ratios(reporter, ratios);

  if (!reporter.empty()) {
    std::printf("\nreal time per call (%s, %d CPUs, %s):\n", Task::name, cpus, cpu.c_str());
    print_case_table(reporter);
    for (const Ratio& r : ratios) print_ratio(r);
    // For information (no goal): what the Jacobians gained, and the kernel's path without L_u.
    std::vector<Ratio> info = {
        {"jacobians_baseline_over_jacobians", "Jacobians_baseline / Jacobians",
         "BM_ValuesAndJacobiansBaseline", "BM_ValuesAndJacobians", 0, false},
        {"jacobians_qf_over_values", "Jacobians without L_u / values", "BM_ValuesAndJacobiansQf", "BM_Values",
         0, false},
        {"jacobians_baseline_over_values_baseline", "baseline: Jacobians / values",
         "BM_ValuesAndJacobiansBaseline", "BM_ValuesBaseline", 0, false},
    };
    compute_ratios(reporter, info);
    for (const Ratio& r : info)
      if (r.measured())
        std::printf("  %-31s %11.2fx %11.2fx   (information)\n", r.label, r.value, r.value_min);
  }

  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << "{\n  \"task\": \"" << json_escape(Task::name) << "\",\n";
    out << "  \"context\": {\"nproc\": " << cpus << ", \"cpu_model\": \"" << json_escape(cpu)
        << "\", \"repetitions\": " << reporter.repetitions()
        << ", \"load_average_start\": " << json_number(load_start)
        << ", \"load_average_end\": " << json_number(load_end) << "},\n";
    out << "  \"self_check\": {\"ok\": " << (check.ok() ? "true" : "false")
        << ", \"max_rel_error\": " << json_number(check.max_rel_error)
        << ", \"allocations\": " << check.allocations << "},\n";
    write_case_json(out, reporter);
    write_ratios_json(out, ratios);
    out << "\n}\n";
    if (!out) {
      std::fprintf(stderr, "tasc-bench-task: cannot write %s\n", json_path.c_str());
      return 1;
    }
    std::printf("wrote %s\n", json_path.c_str());
  }
  return reporter.any_error() ? 1 : 0;
}
