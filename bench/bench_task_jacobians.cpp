// tasc-bench-task: what the exact Jacobians the task compiler generates cost for the RoSta
// task, measured side by side in one run against
//   * the values alone (l, y, z)                        goal: Jacobians / values <= 3x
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
#include <sched.h>

#include <rosta/rosta.hpp>

#include "heap_counter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace {

using Task = tasc::tasks::rosta::Task;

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

void values(const Task::VectorP& P, const Inputs& x, Values& v) {
  Task::loop_constraints(P, x.q, x.f, x.u, v.l);
  Task::outputs(P, x.q, x.f, v.y);
  Task::measurements(P, x.q, x.f, v.z);
}

void values_and_jacobians(const Task::VectorP& P, const Inputs& x, Exact& e) {
  Task::loop_jacobians(P, x.q, x.f, x.u, e.v.l, e.J);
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

void BM_Values(benchmark::State& state) {
  const Setup& s = setup();
  Values v;
  unsigned k = 0;
  for (auto _ : state) {
    values(s.P, s.variants[k], v);
    k = (k + 1) & (kVariants - 1);
    benchmark::DoNotOptimize(v.l.data());
    benchmark::DoNotOptimize(v.y.data());
    benchmark::DoNotOptimize(v.z.data());
    benchmark::ClobberMemory();
  }
}

void BM_ValuesAndJacobians(benchmark::State& state) {
  const Setup& s = setup();
  Exact e;
  unsigned k = 0;
  for (auto _ : state) {
    values_and_jacobians(s.P, s.variants[k], e);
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

// The fastest repetition besides the median: on a shared, noisy host it is the estimate
// least disturbed by other load (reported for information; the goals use the median).
double fastest(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}

BENCHMARK(BM_Values)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_ValuesAndJacobians)->Unit(benchmark::kNanosecond)->ComputeStatistics("min", fastest);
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
  std::uint64_t allocations = 0;          // in one call of each measured body
  bool heap_guard_works = false;          // the counter saw a deliberate allocation
  bool ok() const {
    return direct_ok && closure_residual < 1e-9 && max_rel_error < 1e-5 && feature_jacobians_mismatch == 0 &&
           allocations == 0 && heap_guard_works;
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

  Exact e;
  FiniteDifferences d;
  Values v;
  Task::VectorL l;
  Task::FeatureBlocks Lf;
  for (auto& b : Lf) b.setZero();
  Task::VectorF f = s.base.f;
  const std::uint64_t before = tasc::bench::heap_allocations();
  values(s.P, s.base, v);
  values_and_jacobians(s.P, s.base, e);
  finite_differences(s.P, s.base, d);
  Task::feature_jacobians(s.P, s.base.q, s.base.f, s.base.u, l, Lf);
  const bool ok = Task::features_direct(s.P, s.base.q, s.base.u, f);
  c.allocations = tasc::bench::heap_allocations() - before;
  {  // positive control: the counter does see allocations
    int* p = new int(1);
    benchmark::DoNotOptimize(p);
    delete p;
    c.heap_guard_works = tasc::bench::heap_allocations() - before > c.allocations;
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
  return c;
}

// -------------------------------------------------------------- reporting and main

constexpr const char* kCaseOrder[] = {"BM_Values", "BM_ValuesAndJacobians", "BM_FiniteDifferences",
                                      "BM_FeatureJacobians", "BM_FeaturesDirect"};

// Forwards everything to the console reporter and keeps, per case, the median real time
// (the "median" aggregate, or the median of the single repetitions when there is none).
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  struct Case {
    std::vector<double> repetitions_ns, repetitions_cpu_ns;
    double median_ns = -1;
    double min_ns = -1;
    double median_cpu_ns = -1;  // only from the "median" aggregate
    bool error = false;
  };

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      Case& c = cases_[r.run_name.function_name];
      repetitions_ = std::max(repetitions_, r.repetitions);
      if (r.error_occurred) {
        c.error = true;
        continue;
      }
      const double ns = r.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(r.time_unit) * 1e9;
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name == "median") {
          c.median_ns = ns;
          c.median_cpu_ns = r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit) * 1e9;
        }
        if (r.aggregate_name == "min") c.min_ns = ns;
      } else {
        c.repetitions_ns.push_back(ns);
        c.repetitions_cpu_ns.push_back(r.GetAdjustedCPUTime() /
                                       benchmark::GetTimeUnitMultiplier(r.time_unit) * 1e9);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

  // Median real time of a case in ns, or a negative number if it did not run.
  double median_ns(const std::string& name) const {
    auto it = cases_.find(name);
    if (it == cases_.end() || it->second.error) return -1;
    return it->second.median_ns >= 0 ? it->second.median_ns : median(it->second.repetitions_ns);
  }
  // Median CPU time in ns (much below the real time when other load preempts the benchmark).
  double median_cpu_ns(const std::string& name) const {
    auto it = cases_.find(name);
    if (it == cases_.end() || it->second.error) return -1;
    return it->second.median_cpu_ns >= 0 ? it->second.median_cpu_ns : median(it->second.repetitions_cpu_ns);
  }
  // Fastest repetition in ns (the "min" aggregate, else the minimum of the repetitions seen).
  double min_ns(const std::string& name) const {
    auto it = cases_.find(name);
    if (it == cases_.end() || it->second.error) return -1;
    const Case& c = it->second;
    if (c.min_ns >= 0) return c.min_ns;
    if (c.repetitions_ns.empty()) return -1;
    return *std::min_element(c.repetitions_ns.begin(), c.repetitions_ns.end());
  }
  bool any_error() const {
    return std::any_of(cases_.begin(), cases_.end(), [](const auto& kv) { return kv.second.error; });
  }
  bool empty() const { return cases_.empty(); }
  std::int64_t repetitions() const { return repetitions_; }
  // The cases that ran, in registration order (the order of kCaseOrder, then any others).
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const char* n : kCaseOrder)
      if (cases_.count(n)) out.push_back(n);
    for (const auto& kv : cases_)
      if (std::find(out.begin(), out.end(), kv.first) == out.end()) out.push_back(kv.first);
    return out;
  }

 private:
  static double median(std::vector<double> t) {
    if (t.empty()) return -1;
    std::sort(t.begin(), t.end());
    const std::size_t n = t.size();
    return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
  }

  std::map<std::string, Case> cases_;
  std::int64_t repetitions_ = 0;
};

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        const auto start = line.find_first_not_of(" \t", colon + 1);
        return start == std::string::npos ? std::string() : line.substr(start);
      }
    }
  }
  return "unknown";
}

int online_cpus() {  // what nproc prints: the CPUs this process may run on
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return CPU_COUNT(&set);
  return static_cast<int>(std::thread::hardware_concurrency());
}

std::string json_escape(std::string_view s) {
  std::string out;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(ch));
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

std::string json_number(double x) {
  if (!std::isfinite(x) || x < 0) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

struct Ratio {
  const char* key;
  const char* label;
  const char* numerator;
  const char* denominator;
  double goal;
  bool at_most;           // goal is an upper bound (else a lower bound)
  double value = -1;      // from the medians (what the goal is judged on)
  double value_min = -1;  // from the fastest repetitions (information)
  bool measured() const { return value >= 0; }
  bool pass() const { return measured() && (at_most ? value <= goal : value >= goal); }
};

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

}  // namespace

int main(int argc, char** argv) {
  // Our own options first; everything else goes to Google Benchmark.
  std::string json_path;
  if (const char* env = std::getenv("TASC_BENCH_JSON")) json_path = env;
  bool has_repetitions = false, has_interleaving = false, has_aggregates = false;
  std::vector<char*> args{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
      continue;
    }
    if (starts_with(a, "--json=")) {
      json_path = std::string(a.substr(7));
      continue;
    }
    if (a == "--help" || a == "-h") {
      std::cout
          << "tasc-bench-task: exact Jacobians of the compiled RoSta task vs values and finite differences\n"
             "  --json FILE   also write medians and ratios to FILE (or TASC_BENCH_JSON=FILE)\n"
             "  defaults: --benchmark_repetitions=15 --benchmark_enable_random_interleaving=true\n"
             "            --benchmark_display_aggregates_only=true\n\n";
    }
    has_repetitions = has_repetitions || starts_with(a, "--benchmark_repetitions");
    has_interleaving = has_interleaving || starts_with(a, "--benchmark_enable_random_interleaving");
    has_aggregates = has_aggregates || starts_with(a, "--benchmark_display_aggregates_only") ||
                     starts_with(a, "--benchmark_report_aggregates_only");
    args.push_back(argv[i]);
  }
  std::string repetitions_flag = "--benchmark_repetitions=15";
  std::string interleaving_flag = "--benchmark_enable_random_interleaving=true";
  std::string aggregates_flag = "--benchmark_display_aggregates_only=true";
  if (!has_repetitions) args.push_back(repetitions_flag.data());
  if (!has_interleaving) args.push_back(interleaving_flag.data());
  if (!has_aggregates) args.push_back(aggregates_flag.data());
  int n = static_cast<int>(args.size());
  args.push_back(nullptr);

  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;

  const SelfCheck check = self_check();
  std::printf(
      "self check: features_direct %s, |l| at chi_f_direct %.2e, exact vs finite differences "
      "max rel error %.2e (%s), feature_jacobians vs loop_jacobians %.2e, heap allocations %llu%s: %s\n",
      check.direct_ok ? "ok" : "FAILED", check.closure_residual, check.max_rel_error,
      check.worst_block.c_str(), check.feature_jacobians_mismatch,
      static_cast<unsigned long long>(check.allocations),
      check.heap_guard_works ? "" : " (counter not working)", check.ok() ? "ok" : "WARNING");
  std::fflush(stdout);

  const std::string cpu = cpu_model();
  const int cpus = online_cpus();
  benchmark::AddCustomContext("task", Task::name);
  benchmark::AddCustomContext("cpu_model", cpu);
  benchmark::AddCustomContext("nproc", std::to_string(cpus));

  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  Ratio ratios[] = {
      {"jacobians_over_values", "Jacobians / values", "BM_ValuesAndJacobians", "BM_Values", 3.0, true},
      {"finite_differences_over_jacobians", "finite differences / Jacobians", "BM_FiniteDifferences",
       "BM_ValuesAndJacobians", 20.0, false},
  };
  for (Ratio& r : ratios) {
    const double num = reporter.median_ns(r.numerator), den = reporter.median_ns(r.denominator);
    if (num >= 0 && den > 0) r.value = num / den;
    const double num_min = reporter.min_ns(r.numerator), den_min = reporter.min_ns(r.denominator);
    if (num_min >= 0 && den_min > 0) r.value_min = num_min / den_min;
  }

  if (!reporter.empty()) {
    std::printf("\nreal time per call (%s, %d CPUs, %s):\n", Task::name, cpus, cpu.c_str());
    std::printf("  %-31s %12s %12s %15s\n", "", "median", "fastest", "median CPU");
    for (const std::string& name : reporter.names()) {
      const double t = reporter.median_ns(name);
      if (t >= 0)
        std::printf("  %-31s %9.1f ns %9.1f ns %12.1f ns\n", name.c_str(), t, reporter.min_ns(name),
                    reporter.median_cpu_ns(name));
      else
        std::printf("  %-31s %12s\n", name.c_str(), "ERROR");
    }
    for (const Ratio& r : ratios) {
      if (r.measured())
        std::printf("  %-31s %11.2fx %11.2fx   goal (median) %s %gx: %s\n", r.label, r.value, r.value_min,
                    r.at_most ? "<=" : ">=", r.goal, r.pass() ? "PASS" : "MISS");
      else
        std::printf("  %-31s %12s   (%s or %s not run)\n", r.label, "n/a", r.numerator, r.denominator);
    }
  }

  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << "{\n  \"task\": \"" << json_escape(Task::name) << "\",\n";
    out << "  \"context\": {\"nproc\": " << cpus << ", \"cpu_model\": \"" << json_escape(cpu)
        << "\", \"repetitions\": " << reporter.repetitions() << "},\n";
    out << "  \"self_check\": {\"ok\": " << (check.ok() ? "true" : "false")
        << ", \"max_rel_error\": " << json_number(check.max_rel_error)
        << ", \"allocations\": " << check.allocations << "},\n";
    out << "  \"median_real_time_ns\": {";
    bool first = true;
    for (const std::string& name : reporter.names()) {
      out << (first ? "\n" : ",\n") << "    \"" << json_escape(name)
          << "\": " << json_number(reporter.median_ns(name));
      first = false;
    }
    out << "\n  },\n  \"min_real_time_ns\": {";
    first = true;
    for (const std::string& name : reporter.names()) {
      out << (first ? "\n" : ",\n") << "    \"" << json_escape(name)
          << "\": " << json_number(reporter.min_ns(name));
      first = false;
    }
    out << "\n  },\n  \"median_cpu_time_ns\": {";
    first = true;
    for (const std::string& name : reporter.names()) {
      out << (first ? "\n" : ",\n") << "    \"" << json_escape(name)
          << "\": " << json_number(reporter.median_cpu_ns(name));
      first = false;
    }
    out << "\n  },\n  \"ratios\": {";
    first = true;
    for (const Ratio& r : ratios) {
      out << (first ? "\n" : ",\n") << "    \"" << r.key << "\": {\"value\": " << json_number(r.value)
          << ", \"value_from_min\": " << json_number(r.value_min) << ", \""
          << (r.at_most ? "goal_max" : "goal_min") << "\": " << json_number(r.goal)
          << ", \"pass\": " << (r.measured() ? (r.pass() ? "true" : "false") : "null") << "}";
      first = false;
    }
    out << "\n  }\n}\n";
    if (!out) {
      std::fprintf(stderr, "tasc-bench-task: cannot write %s\n", json_path.c_str());
      return 1;
    }
    std::printf("wrote %s\n", json_path.c_str());
  }
  return reporter.any_error() ? 1 : 0;
}
