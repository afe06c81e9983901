// The loop's one job here: what a run is asked to do (RunSettings), the ranges of its
// numbers (limits) and their check (validate(), in simulation.cpp). Every face sets these:
// `tasc run`'s options, Python's tasc.run(), the C API's runs.
#pragma once

#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/measurement.hpp>
#include <tasc/loop/telemetry.hpp>
#include <tasc/realtime/periodic_runner.hpp>
#include <tasc/sim/world_settings.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace tasc::loop {

/// Sensors that cannot see for a while (names or prefixes, [from, to) s).
using Blackout = sim::Blackout;

/// Makes the source of a configured sensor that is neither CANopen (hal makes those) nor the
/// simulated world (the loop makes that): `kind: dds`, by the faces that link DDS
/// (bindings/dds). Throws std::invalid_argument naming what is wrong.
using SourceFactory = std::function<std::unique_ptr<hal::MeasurementSource>(const hal::SensorConfig&)>;

/// How a run stops when it is asked to (SIGTERM / SIGINT through RunSettings::stop_requests):
/// the commands ramped to zero within ramp_seconds, or CiA 402 quick stop; then the hardware's
/// stop sequence (RobotHardware::safe_stop: disable voltage, NMT as configured), the time
/// series and the summary complete up to the stop.
struct StopSettings {
  double ramp_seconds = 0.5;  // s; 0: zero at once (limits::stop_ramp)
  bool quick_stop = false;    // quick stop instead of the ramp
};

/// The kernel's command limits (TaskKernel::Settings::max_velocity / max_acceleration): when
/// an actuator's commanded velocity would exceed its limit, every command is scaled by the same
/// factor (the motion keeps its direction), and no command changes by more than its
/// acceleration x period in a cycle. By kind (the task's joints; the cart's wheels), and per
/// actuator by name: a joint by its robot coordinate ("arm.q3"), a wheel as "wheel.left" or
/// "wheel.right". On hardware, a drive's own max_velocity (hal configuration) lowers its
/// actuator's velocity limit, so that the drive never clamps one axis alone.
struct ActuatorLimit {
  double velocity = 0;      // rad/s; 0: the kind's
  double acceleration = 0;  // rad/s^2; 0: the kind's
};
struct CommandLimits {
  double joint_velocity = 1.0, joint_acceleration = 10.0;  // rad/s, rad/s^2
  double wheel_velocity = 5.0, wheel_acceleration = 20.0;  // rad/s, rad/s^2 (of the wheels)
  std::map<std::string, ActuatorLimit> actuators;          // by actuator name, over the kind's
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
  CommandLimits limits;                 // velocity and acceleration limits of the commands
  std::vector<double> start_offset;     // added to the taught chi_q (default: a fixed offset)
  std::vector<Blackout> blackouts;      // sensors that cannot see for a while
  std::vector<sim::SensorTiming> sensor_timing;  // sensors with a frame rate and a latency (default: none)
  std::string hal_config;  // hal configuration file (YAML); empty: the built-in sim backend
  /// The hal configuration parsed already (a cell file's inline `hal:` section), used instead
  /// of reading hal_config (which then names the cell file); nullptr: none.
  std::shared_ptr<const hal::HalConfig> hal;

  // ----- pacing -------------------------------------------------------------------------------
  bool realtime = false;  // true: paced in real time by the periodic runner (see above)
  realtime::OverrunPolicy overrun = realtime::OverrunPolicy::skip;
  double watchdog_deadline = 0.05;   // s: a HAL read or write longer than this stops the drives; 0: off
  std::size_t ring_capacity = 4096;  // records from the cycle to the logging thread
  realtime::RealtimeSettings rt;     // SCHED_FIFO priority, CPU, memory lock, prefault

  // ----- outside the loop (real-time runs only) ---------------------------------------------
  LoopTelemetry* telemetry = nullptr;  // state out, commands in (the DDS bridge); not owned
  SourceFactory sensor_sources;  // the hal configuration's `kind: dds` sensors (empty: none can be made)

  // ----- starting and stopping (a deployed cell) ---------------------------------------------
  StopSettings stop;
  /// Refuse to start without SCHED_FIFO and memory lock (rather than run degraded).
  bool require_rt = false;
  /// Asked before real drives move to the start pose, with what will move and how far (a text,
  /// one line per drive); false: the run ends without moving. Empty: no question (`--yes`; the
  /// built-in simulation never asks).
  std::function<bool(const std::string& plan)> confirm_start_move;
  /// Stop requests so far, set by a signal handler (lock-free): 1 = a controlled stop (`stop`),
  /// 2 or more = quick stop and exit at once. Read by the cycle at its boundary. nullptr: none.
  const std::atomic<int>* stop_requests = nullptr;
  /// The signal of the first stop request (its number, stored by the same handler), for the
  /// run's note ("stopped by signal (SIGTERM) at t = ..."); nullptr or 0: "stopped by request".
  const std::atomic<int>* stop_signal = nullptr;
};

/// The world of a run: RunSettings' world settings, errors beginning "run: " (the kernel's
/// run and `tasc simcart` build the same world from the same settings).
inline sim::WorldSettings world_settings(const RunSettings& s) {
  sim::WorldSettings w;
  w.disturbance = s.disturbance;
  w.uncertainty = s.uncertainty;
  w.seed = s.seed;
  w.noise = s.noise;
  w.teach = s.teach;
  w.start_offset = s.start_offset;
  w.blackouts = s.blackouts;
  w.timing = s.sensor_timing;
  w.context = "run";
  return w;
}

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
// SensorTiming::rate (and <= rate: a sensor faster than the loop is read once a cycle) and
// ::latency (a reading older than the kernel's max_measurement_age, 0.2 s, is not used; the
// world keeps the frames in flight, latency x rate of them).
inline constexpr SettingRange sensor_rate{0, 1e5, true, "Hz"};
inline constexpr SettingRange sensor_latency{0, 1, false, "s"};
inline constexpr SettingRange stop_ramp{0, 60, false, "s"};  // StopSettings::ramp_seconds (0: zero at once)
// CommandLimits: velocities and accelerations of the actuators (joints and wheels).
inline constexpr SettingRange max_velocity{0, 100, true, "rad/s"};
inline constexpr SettingRange max_acceleration{0, 1e5, true, "rad/s^2"};
// The DDS face's (bindings/dds; `tasc run --dds-...` and a cell file's `dds:`).
inline constexpr SettingRange dds_reference_span{0, 1e6, true, "output tolerances"};
inline constexpr SettingRange dds_diagnostics_period{0.001, 3600, false, "s"};
inline constexpr int max_dds_domain = 232;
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
/// rows); require_rt only with the real-time loop, SCHED_FIFO and the memory lock asked for;
/// teach values against the range of their feature coordinate; a sensor timing's rate
/// and latency, its rate at most `rate`, and no name in two sensor timings. Throws
/// std::invalid_argument naming the setting and its value. run_simulation() calls it first
/// (names in teach, gains, uncertainty, blackouts, sensor timings and estimate are checked
/// by the loop and the world: a name that matches no measurement, prefixes that overlap).
void validate(const RunSettings& settings, SettingNames names = SettingNames::fields);

}  // namespace tasc::loop
