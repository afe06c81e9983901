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

#include <tasc/loop/settings.hpp>
#include <tasc/loop/telemetry.hpp>
#include <tasc/realtime/periodic_runner.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace tasc::loop {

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
  std::int64_t loop_start_ns = 0;       // a bus: CLOCK_MONOTONIC of the loop's period 0 (t = 0); 0: none
  std::string fault;                    // the hardware's fault at the end, empty if none
  bool stop_sequence_ok = true;         // the stop sequence at the end completed (RobotHardware::safe_stop)
};

/// How a run ended on a stop request (RunSettings::stop_requests, `tasc set --mode stop`).
struct StopSummary {
  bool requested = false;  // the loop ended on a stop request, before its seconds were done
  std::string by;          // "signal (SIGTERM)", "request", "command (mode stop)"
  double t = 0;            // s: the cycle that saw the request
  double ramp = 0;         // s: the ramp to zero (StopSettings::ramp_seconds); quick stop: 0
  bool quick = false;      // ended with quick stop (StopSettings::quick_stop, or a second request)
  double quick_t = -1;     // s: a second request turned the ramp into quick stop then; -1: it did not
  double ended = 0;        // s: the loop's last cycle
};

struct OutputSummary {
  std::string name, unit;
  double reference = 0, final = 0, error = 0, tolerance = 0;
  bool converged = false;
  double time_to_converge = -1;  // last time it was outside tolerance (s), -1 if never inside
};

/// One task measurement over the run's loop cycles (not the bring-up): how often it was valid,
/// how old its readings were, when it could not be seen (loop::MeasurementHealthCounter).
struct MeasurementHealth {
  std::string name;  // the task's measurement, "a.force_z"
  std::string
      source;  // the sensor value it is bound to, "ft.fz"; "chi_q": a robot coordinate read from chi_q
  std::uint64_t valid_cycles = 0, invalid_cycles = 0;  // loop cycles
  /// Valid, but not used by the kernel: older than its max_measurement_age or its history
  /// (TaskKernel::CycleReport::stale_measurements).
  std::uint64_t stale_cycles = 0;
  double max_age = 0;     // s, the largest age of a valid reading (0: none valid)
  double median_age = 0;  // s, of the valid readings (within 2.3 %; exact for ages that repeat)
  struct Interval {
    double from = 0, to = -1;  // loop time t (s); invalid from `from` until the valid cycle at `to`; to < 0:
                               // still at the end
  };
  /// The first kMaxIntervals intervals in which it was invalid (from the start, or after having
  /// been valid), in time order.
  std::vector<Interval> invalid;
  std::uint64_t more_intervals = 0;  // intervals after those, not kept
  static constexpr int kMaxIntervals = 16;
  bool ever_invalid() const { return invalid_cycles > 0; }
  /// Valid cycles in % of all loop cycles (100 without cycles).
  double valid_percent() const;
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
  std::vector<MeasurementHealth> measurements;  // one per task measurement, in task order
  StopSummary stop;
  size_t rows() const { return columns.empty() ? 0 : data.size() / columns.size(); }
  double at(size_t row, const std::string& column) const;
  std::vector<double> column(const std::string& name) const;
};

/// The run ended before its loop, nothing left moving: a stop request during the bring-up
/// (configure, the start move, the wait for fresh readings: the start move stopped, zero /
/// quick stop), the start move not confirmed (RunSettings::confirm_start_move), or the
/// real-time set-up not granted with RunSettings::require_rt. The hardware's stop sequence
/// ran before it was thrown (stop_sequence_ok: it completed).
class RunNotStarted : public std::runtime_error {
 public:
  enum class Reason { stop_requested, not_confirmed, realtime_denied };
  RunNotStarted(Reason r, const std::string& what) : std::runtime_error(what), reason(r) {}
  Reason reason;
  bool stop_sequence_ok = true;
};

/// Runs the closed loop of `settings.task`; throws std::invalid_argument on bad settings,
/// RunNotStarted when it ended before its loop (above).
RunResult run_simulation(const RunSettings& settings);

void write_csv(const RunResult& r, const std::string& path);
std::string summary_json(const RunResult& r);
std::string summary_text(const RunResult& r);
/// The timing block of a real-time run (empty for a fast one): set-up granted, wake-up
/// latency and compute time (min / median / p99 / p99.9 / max and a coarse histogram),
/// overruns, missed periods, ring drops, watchdog.
std::string timing_text(const RunResult& r);

}  // namespace tasc::loop
