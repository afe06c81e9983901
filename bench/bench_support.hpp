// What the tasc benchmark binaries share: a Google Benchmark console reporter that keeps
// the median / fastest real time and the median CPU time of every case, the command-line
// handling (--json FILE and the default repetition flags), the machine context (nproc,
// CPU model, load average), ratios against goals, and the small JSON writer.
// Header-only; each binary includes it once.
#pragma once

#include <benchmark/benchmark.h>
#include <sched.h>
#include <tasc/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

namespace tasc::bench {

// The fastest repetition besides the median: on a shared, noisy host it is the estimate
// least disturbed by other load (reported for information; the goals use the median).
inline double fastest(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}

inline double median_of(std::vector<double> t) {
  if (t.empty()) return -1;
  std::sort(t.begin(), t.end());
  const std::size_t n = t.size();
  return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
}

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
    std::map<std::string, double> counters;  // user counters: the median aggregate's, else the last run's
  };

  /// `order`: the registration order of the cases, for names().
  explicit MedianReporter(std::vector<std::string> order) : order_(std::move(order)) {}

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
          for (const auto& [name, counter] : r.counters) c.counters[name] = counter.value;
          c.median_cpu_ns = r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit) * 1e9;
        }
        if (r.aggregate_name == "min") c.min_ns = ns;
      } else {
        c.repetitions_ns.push_back(ns);
        c.repetitions_cpu_ns.push_back(r.GetAdjustedCPUTime() /
                                       benchmark::GetTimeUnitMultiplier(r.time_unit) * 1e9);
        if (c.median_ns < 0)
          for (const auto& [name, counter] : r.counters) c.counters[name] = counter.value;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

  // Median real time of a case in ns, or a negative number if it did not run.
  double median_ns(const std::string& name) const {
    auto it = cases_.find(name);
    if (it == cases_.end() || it->second.error) return -1;
    return it->second.median_ns >= 0 ? it->second.median_ns : median_of(it->second.repetitions_ns);
  }
  // Median CPU time in ns (much below the real time when other load preempts the benchmark).
  double median_cpu_ns(const std::string& name) const {
    auto it = cases_.find(name);
    if (it == cases_.end() || it->second.error) return -1;
    return it->second.median_cpu_ns >= 0 ? it->second.median_cpu_ns
                                         : median_of(it->second.repetitions_cpu_ns);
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
  // A user counter of a case (median over the repetitions, else the last run), or a negative number.
  double counter(const std::string& name, const std::string& key) const {
    auto it = cases_.find(name);
    if (it == cases_.end()) return -1;
    auto c = it->second.counters.find(key);
    return c == it->second.counters.end() ? -1 : c->second;
  }
  bool any_error() const {
    return std::any_of(cases_.begin(), cases_.end(), [](const auto& kv) { return kv.second.error; });
  }
  bool error(const std::string& name) const {
    auto it = cases_.find(name);
    return it != cases_.end() && it->second.error;
  }
  bool empty() const { return cases_.empty(); }
  std::int64_t repetitions() const { return repetitions_; }
  // The cases that ran, in registration order (the order given, then any others).
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const std::string& n : order_)
      if (cases_.count(n)) out.push_back(n);
    for (const auto& kv : cases_)
      if (std::find(out.begin(), out.end(), kv.first) == out.end()) out.push_back(kv.first);
    return out;
  }

 private:
  std::vector<std::string> order_;
  std::map<std::string, Case> cases_;
  std::int64_t repetitions_ = 0;
};

inline std::string cpu_model() {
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

inline int online_cpus() {  // what nproc prints: the CPUs this process may run on
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return CPU_COUNT(&set);
  return static_cast<int>(std::thread::hardware_concurrency());
}

/// The 1-minute load average (/proc/loadavg), or a negative number.
inline double load_average() {
  std::ifstream in("/proc/loadavg");
  double one = -1;
  if (!(in >> one)) return -1;
  return one;
}

/// A string's JSON escape, without the quotes (the one JSON writer, tasc/json.hpp).
inline std::string json_escape(std::string_view s) {
  const std::string q = tasc::json::quoted(s);
  return q.substr(1, q.size() - 2);
}

/// A non-negative measurement as JSON: null if not finite or negative (not measured).
inline std::string json_number(double x) {
  return x < 0 ? "null" : tasc::json::number(x);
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

/// Fills value and value_min of each ratio from the reporter's medians and fastest runs.
inline void compute_ratios(const MedianReporter& reporter, std::vector<Ratio>& ratios) {
  for (Ratio& r : ratios) {
    const double num = reporter.median_ns(r.numerator), den = reporter.median_ns(r.denominator);
    if (num >= 0 && den > 0) r.value = num / den;
    const double num_min = reporter.min_ns(r.numerator), den_min = reporter.min_ns(r.denominator);
    if (num_min >= 0 && den_min > 0) r.value_min = num_min / den_min;
  }
}

inline bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

/// The command line after our own options: --json FILE (or TASC_BENCH_JSON=FILE), and the
/// default statistics flags (15 randomly interleaved repetitions, aggregates only) unless
/// the command line sets them. `extra` sees every other argument first and returns true
/// for one it consumed (with `i` advanced past any value).
struct BenchArgs {
  std::string json_path;
  std::vector<std::string> storage;
  std::vector<char*> argv;
  int argc = 0;
};

inline BenchArgs parse_bench_args(int argc, char** argv, const char* help,
                                  const std::function<bool(int&, int, char**)>& extra = {}) {
  BenchArgs b;
  if (const char* env = std::getenv("TASC_BENCH_JSON")) b.json_path = env;
  bool has_repetitions = false, has_interleaving = false, has_aggregates = false;
  b.argv.push_back(argv[0]);
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--json" && i + 1 < argc) {
      b.json_path = argv[++i];
      continue;
    }
    if (starts_with(a, "--json=")) {
      b.json_path = std::string(a.substr(7));
      continue;
    }
    if (extra && extra(i, argc, argv)) continue;
    if (a == "--help" || a == "-h") std::cout << help;
    has_repetitions = has_repetitions || starts_with(a, "--benchmark_repetitions");
    has_interleaving = has_interleaving || starts_with(a, "--benchmark_enable_random_interleaving");
    has_aggregates = has_aggregates || starts_with(a, "--benchmark_display_aggregates_only") ||
                     starts_with(a, "--benchmark_report_aggregates_only");
    b.argv.push_back(argv[i]);
  }
  b.storage.reserve(3);
  if (!has_repetitions) b.storage.emplace_back("--benchmark_repetitions=15");
  if (!has_interleaving) b.storage.emplace_back("--benchmark_enable_random_interleaving=true");
  if (!has_aggregates) b.storage.emplace_back("--benchmark_display_aggregates_only=true");
  for (std::string& s : b.storage) b.argv.push_back(s.data());
  b.argc = static_cast<int>(b.argv.size());
  b.argv.push_back(nullptr);
  return b;
}

/// Prints the per-case table: median, fastest and median CPU time.
inline void print_case_table(const MedianReporter& reporter, int width = 31) {
  std::printf("  %-*s %12s %12s %15s\n", width, "", "median", "fastest", "median CPU");
  for (const std::string& name : reporter.names()) {
    const double t = reporter.median_ns(name);
    if (t >= 0)
      std::printf("  %-*s %9.1f ns %9.1f ns %12.1f ns\n", width, name.c_str(), t, reporter.min_ns(name),
                  reporter.median_cpu_ns(name));
    else
      std::printf("  %-*s %12s\n", width, name.c_str(), "ERROR");
  }
}

inline void print_ratio(const Ratio& r, int width = 31) {
  if (r.measured())
    std::printf("  %-*s %11.2fx %11.2fx   goal (median) %s %gx: %s\n", width, r.label, r.value, r.value_min,
                r.at_most ? "<=" : ">=", r.goal, r.pass() ? "PASS" : "MISS");
  else
    std::printf("  %-*s %12s   (%s or %s not run)\n", width, r.label, "n/a", r.numerator, r.denominator);
}

/// The three per-case JSON objects (median, fastest, median CPU), each followed by ",\n".
inline void write_case_json(std::ostream& out, const MedianReporter& reporter) {
  const auto section = [&](const char* key, auto value) {
    out << "  \"" << key << "\": {";
    bool first = true;
    for (const std::string& name : reporter.names()) {
      out << (first ? "\n" : ",\n") << "    \"" << json_escape(name) << "\": " << json_number(value(name));
      first = false;
    }
    out << "\n  },\n";
  };
  section("median_real_time_ns", [&](const std::string& n) { return reporter.median_ns(n); });
  section("min_real_time_ns", [&](const std::string& n) { return reporter.min_ns(n); });
  section("median_cpu_time_ns", [&](const std::string& n) { return reporter.median_cpu_ns(n); });
}

/// The "ratios" JSON object (no trailing comma or newline).
inline void write_ratios_json(std::ostream& out, const std::vector<Ratio>& ratios) {
  out << "  \"ratios\": {";
  bool first = true;
  for (const Ratio& r : ratios) {
    out << (first ? "\n" : ",\n") << "    \"" << r.key << "\": {\"value\": " << json_number(r.value)
        << ", \"value_from_min\": " << json_number(r.value_min) << ", \""
        << (r.at_most ? "goal_max" : "goal_min") << "\": " << json_number(r.goal)
        << ", \"pass\": " << (r.measured() ? (r.pass() ? "true" : "false") : "null") << "}";
    first = false;
  }
  out << "\n  }";
}

}  // namespace tasc::bench
