// The simulated closed loop (`tasc run`): the seed's section 1 "Simulations" made real.
// A compiled task's kernel drives the built-in simulated robot; the sensors are computed
// from the true robot positions and a true world with small constant unmodelled
// disturbances in chi_u (the study's "imperfect calibration"); the references are taught
// in that true world (compute_ref.m).
//
// Two ways to run it:
//   realtime = false (the default of RunSettings, what tests and run_simulation callers get):
//     the simulated time runs as fast as the machine can compute it, cycle after cycle.
//   realtime = true (the default of `tasc run`; `tasc run --fast` turns it off): the cycle
//     runs in the fixed-rate loop of tasc::realtime::PeriodicRunner at `rate` in real time,
//     with its real-time set-up, overrun policy, watchdog and timing statistics; the time
//     series goes through the runner's lock-free ring to a non-real-time logging thread.
#pragma once

#include <tasc/realtime/periodic_runner.hpp>
#include <tasc/loop/telemetry.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace tasc::loop {

struct Blackout {
  std::vector<std::string> measurements;  // names, or a prefix such as "b" for b.u and b.v
  double from = 0, to = 0;                // seconds
};

struct RunSettings {
  std::string task = "rosta";
  double seconds = 20;
  double rate = 1000;                         // Hz, kernel and simulation
  double log_rate = 100;                      // Hz, rows in the time series
  double progress_interval = 0;               // s of simulated time between progress lines on stderr; 0: none
  double disturbance = 0.005;                 // true chi_u = nominal + U(-d, d) per coordinate (m, rad)
  std::map<std::string, double> uncertainty;  // true chi_u offsets by name, replacing the random ones
  std::uint64_t seed = 1;
  std::vector<std::string> estimate{
      "default"};                       // chi_u groups or coordinates; "default": the first group; "none"
  double noise = 0;                     // measurement noise, in units of each output's tolerance (std)
  std::map<std::string, double> teach;  // feature coordinates of the taught pose (default a.z = -0.005)
  std::map<std::string, double> gains;  // K_p per output name (default 2)
  std::vector<double> start_offset;     // added to the taught chi_q (default: a fixed offset)
  std::vector<Blackout> blackouts;      // sensors that cannot see for a while
  std::string hal_config;               // hal configuration file (YAML); empty: the built-in sim backend

  // ----- pacing -------------------------------------------------------------------------------
  bool realtime = false;  // true: paced in real time by the periodic runner (see above)
  realtime::OverrunPolicy overrun = realtime::OverrunPolicy::skip;
  double watchdog_deadline = 0.05;   // s: a HAL read or write longer than this stops the drives; 0: off
  std::size_t ring_capacity = 4096;  // records from the cycle to the logging thread
  realtime::RealtimeSettings rt;     // SCHED_FIFO priority, CPU, memory lock, prefault

  // ----- outside the loop (real-time runs only) ---------------------------------------------
  LoopTelemetry* telemetry = nullptr;  // state out, commands in (the DDS bridge); not owned
};

/// The range of a numeric setting: finite, lo <= v (lo < v if lo_open) and v <= hi, in `unit`.
/// One home for the ranges of RunSettings (validate() below) and of the `tasc run` options.
struct SettingRange {
  double lo = 0, hi = 0;
  bool lo_open = false;
  const char* unit = "";
  bool contains(double v) const;
  /// "(0, 1e+06] s"
  std::string text() const;
  /// "" if v is within, else "must be a finite number in (0, 1e+06] s, got inf".
  std::string check(double v) const;
};

namespace limits {
inline constexpr SettingRange seconds{0, 1e6, true, "s"};                 // RunSettings::seconds
inline constexpr SettingRange rate{1, 1e5, false, "Hz"};                  // rate
inline constexpr SettingRange log_rate{0, 1e5, true, "Hz"};               // log_rate (and <= rate)
inline constexpr SettingRange progress{0, 1e6, false, "s"};               // progress_interval (0: none)
inline constexpr SettingRange disturbance{0, 0.5, false, "m or rad"};     // disturbance
inline constexpr SettingRange uncertainty{-0.5, 0.5, false, "m or rad"};  // uncertainty offsets
inline constexpr SettingRange noise{0, 100, false, "output tolerances"};  // noise
inline constexpr SettingRange gain{0, 1e4, false, "1/s"};                 // gains
inline constexpr SettingRange watchdog{0, 10, false, "s"};                // watchdog_deadline (0: off)
inline constexpr SettingRange blackout{0, 1e6, false, "s"};               // Blackout::from, to
inline constexpr SettingRange start_offset{-1e3, 1e3, false, "m or rad"};
// Teach values: within the feature coordinate's range (TaskInfo; default +-1e3 m or rad).
inline constexpr double max_cycles = 1e9;    // seconds * rate
inline constexpr double max_rows = 250'000;  // seconds * log_rate: rows of the time series in memory
inline constexpr std::size_t min_ring_capacity = 2, max_ring_capacity = std::size_t{1} << 24;
inline constexpr int max_priority = 99, max_cpu = 4095;
}  // namespace limits

/// How validate() names a setting in its messages: by its RunSettings field ("seconds",
/// what Python and C callers set) or by its `tasc run` option ("--seconds").
enum class SettingNames { fields, options };

/// Checks every numeric setting against `limits`: finite, in range, log_rate <= rate, and the
/// products that size the run (seconds * rate cycles) and its time series (seconds * log_rate
/// rows); teach values against the range of their feature coordinate. Throws
/// std::invalid_argument naming the setting and its value. run_simulation() calls it first
/// (names in teach, gains, uncertainty, blackouts and estimate are checked by the loop).
void validate(const RunSettings& settings, SettingNames names = SettingNames::fields);

/// The timing of a real-time run (RunSettings::realtime).
struct RealtimeRunSummary {
  bool enabled = false;  // false: simulated time as fast as possible, nothing below is set
  realtime::RunnerReport report;
  /// The non-empty histogram bins: {lower ns, upper ns (exclusive), count}.
  std::vector<std::array<std::int64_t, 3>> latency_bins, compute_bins;
  std::uint64_t rows_from_ring = 0;  // time-series rows the logging thread wrote
};

/// The hardware the loop drove.
struct HardwareSummary {
  std::string backend = "sim";          // "sim" or "socketcan"
  std::string config;                   // the hal configuration file, empty for the built-in one
  std::vector<double> drive_positions;  // rad, the last reading of every drive (joints, wheels)
  double start_move_seconds = 0;        // moving the drives to the start pose (real hardware)
  std::string fault;                    // the hardware's fault at the end, empty if none
};

struct OutputSummary {
  std::string name, unit;
  double reference = 0, final = 0, error = 0, tolerance = 0;
  bool converged = false;
  double time_to_converge = -1;  // last time it was outside tolerance (s), -1 if never inside
};

struct RunResult {
  std::string task;
  bool converged = false;
  double seconds = 0;
  int cycles = 0;
  std::vector<OutputSummary> outputs;
  std::uint32_t faults = 0;
  double max_loop_residual = 0;        // worst |l| of the kernel's chi_f along the run
  double max_true_loop_residual = 0;   // worst |l(chi_q, chi_f_true, chi_u_true)| of the simulated world
  std::vector<std::string> estimated;  // names of the estimated chi_u entries
  std::vector<double> estimate_final, estimate_true;
  std::vector<std::string> columns;  // time series, row-major
  std::vector<double> data;
  /// Why the run ended as it did, where the table does not say it (e.g. references changed by
  /// command that conflict with the taught ones); one sentence each.
  std::vector<std::string> notes;
  RealtimeRunSummary realtime;  // timing statistics of a real-time run
  HardwareSummary hardware;
  size_t rows() const { return columns.empty() ? 0 : data.size() / columns.size(); }
  double at(size_t row, const std::string& column) const;
  std::vector<double> column(const std::string& name) const;
};

/// Runs the closed loop of `settings.task`; throws std::invalid_argument on bad settings.
RunResult run_simulation(const RunSettings& settings);

void write_csv(const RunResult& r, const std::string& path);
std::string summary_json(const RunResult& r);
std::string summary_text(const RunResult& r);
/// The timing block of a real-time run (empty for a fast one): set-up granted, wake-up
/// latency and compute time (min / median / p99 / p99.9 / max and a coarse histogram),
/// overruns, missed periods, ring drops, watchdog.
std::string timing_text(const RunResult& r);

}  // namespace tasc::loop
