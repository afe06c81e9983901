// The loop's one job here: the state its jobs share, LoopCore<Task>, declared in one place.
// Each job defines its members in its own header:
//
//   kernel_defaults.hpp  the kernel's settings for the run
//   bring_up.hpp         hardware bring-up: attach_hardware(), start_hardware(), hand_over(),
//                        stop_hardware()
//   phases.hpp           the cycle's phases: read(), control(), write()
//   progress.hpp         progress lines on stderr
//   rows.hpp             the time series and the summary: columns, row(), finish()
//   commands.hpp         telemetry and commands: apply(), loop_layout(), publish()
//   stop.hpp             the stop on request: poll_stop(), the ramp to zero, quick stop
//   logger.hpp           the logging thread: consume()
//   closed_loop.hpp      composes them: build(), run_fast(), run_realtime()
//
// The simulated world (true chi_u, teaching, start, sensors) is tasc::sim::SimulatedWorld.
#pragma once

#include <tasc/hal/hardware.hpp>
#include <tasc/loop/hardware_setup.hpp>
#include <tasc/loop/health.hpp>
#include <tasc/loop/kernel_defaults.hpp>
#include <tasc/loop/log.hpp>
#include <tasc/loop/model_check.hpp>
#include <tasc/loop/simulation.hpp>
#include <tasc/loop/telemetry.hpp>
#include <tasc/realtime/periodic_runner.hpp>
#include <tasc/sim/world.hpp>
#include <tasc/sim/world_source.hpp>
#include <tasc/task_kernel.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

namespace tasc::loop {

template <class Task>
struct LoopCore {
  using Kernel = TaskKernel<Task>;
  using VectorP = typename Task::VectorP;
  using VectorQ = typename Task::VectorQ;
  using VectorF = typename Task::VectorF;
  using VectorU = typename Task::VectorU;
  using VectorY = typename Task::VectorY;
  using VectorZ = typename Task::VectorZ;
  using VectorA = typename Kernel::VectorA;
  static constexpr int nq = Task::nq, nu = Task::nu, ny = Task::ny, nz = Task::nz, na = Task::na;
  /// Columns of the time series at most: t, (y, y_ref, valid) per output, chi_q, commands,
  /// estimated chi_u, faults, stale.
  static constexpr int kMaxColumns = 3 + 3 * ny + nq + na + nu;
  /// The longest stall of the loop the kernel integrates over (s); a longer one is a fault.
  static constexpr double kMaxStallSeconds = 1.0;
  /// Opens the hardware for the run; nullptr: only the built-in sim backend.
  using OpenHardware = BoundHardware (*)(const RunSettings&, const RobotLayout&);
  using Values = std::array<double, kMaxColumns>;

  /// The runner's record of a cycle (run_realtime: through its ring to the logging thread).
  struct Row {
    std::uint64_t period = 0;
    Values values{};
    // telemetry only
    VectorF f_hat = VectorF::Zero();
    LoopMode mode = LoopMode::run;
    VectorZ z = VectorZ::Zero();  // every measurement as the kernel got it, valid, age (s)
    std::array<bool, nz> z_valid{};
    std::array<double, nz> z_age{};
  };

  /// before_hardware: called once the kernel and the logging are set up and the hardware is
  /// attached (opened and bound, not started), right before the hardware starts (run_realtime:
  /// the runner's set-up). A failure after the hardware
  /// started stops it (safe_stop) before the exception leaves (closed_loop.hpp).
  LoopCore(const RunSettings& settings, OpenHardware open,
           const std::function<void(LoopCore&)>& before_hardware = {});

  // ----- the run, the world and the kernel --------------------------------------------------
  const RunSettings& s;
  VectorP P = Task::default_parameters();
  VectorU u_nominal = Kernel::nominal_uncertainty();
  std::unique_ptr<sim::SimulatedWorld<Task>> world;
  std::vector<int> subset;  // the estimated chi_u
  VectorY targets;
  std::unique_ptr<Kernel> kernel;
  bool started = false;  // the kernel has started (the construction is complete)
  typename Kernel::Inputs in;
  VectorA cmd = VectorA::Zero();
  VectorQ q;
  typename Task::VectorL l;
  double dt = 0;
  int cycles = 0, decimation = 1, columns = 0;
  RunResult result;

  // ----- bring_up.hpp -----------------------------------------------------------------------
  std::unique_ptr<hal::RobotHardware> hw;
  hal::MonotonicClock clock;
  bool monotonic = false;          // the hardware runs on CLOCK_MONOTONIC (a bus), else on simulated time
  bool hw_ok = true;               // the last hardware read succeeded
  std::int64_t now_ns = 0;         // the time of this cycle's read, for its write
  std::int64_t last_write_ns = 0;  // the start phase's last hardware write (CLOCK_MONOTONIC; a bus)
  std::vector<double> drive_cmd;
  std::vector<int> drive_of;  // the drive of each actuator (bound by name)
  std::vector<std::unique_ptr<sim::WorldSource<Task>>> world_sources;  // the world behind the hardware
  /// Each measurement's hardware channel (hal::RobotHardware::measurement_index), -1: a robot
  /// coordinate read from chi_q (not bound); the last capture stamp seen (new sample or held).
  std::array<int, nz> channel{};
  std::array<std::int64_t, nz> last_stamp{};
  /// What each measurement is bound to: "sensor.value", or "chi_q" (set up by bind_sensors()).
  std::vector<std::string> measurement_source;
  static RobotLayout layout();
  /// Adds the world's sources, binds the measurements and checks that each is there (not real-time).
  void bind_sensors(const BoundHardware& b);
  /// The hardware's time of the simulated time t (the sim backend advances by differences).
  static std::int64_t sim_time_ns(double t) { return static_cast<std::int64_t>(std::llround(t * 1e9)); }
  void attach_hardware(OpenHardware open);
  /// Each actuator's velocity limit in `d` lowered to its drive's max_velocity (the hal
  /// configuration's), said in the log when it lowers one.
  void lower_to_drive_limits(KernelDefaults& d) const;
  void start_hardware(const VectorQ& q_start, const typename Kernel::Settings& ks);
  std::int64_t hand_over();
  void stop_hardware();
  std::vector<std::string> drive_labels;   // by drive, for the start move's plan
  std::vector<double> drive_max_velocity;  // by drive, rad/s (the hal configuration's; empty: none)
  /// The start move's plan: one line per drive, from its position to its target, and a total.
  std::string start_move_plan(const std::vector<double>& target, const hal::MoveSettings& m) const;
  /// Asks settings.confirm_start_move (on a thread of its own) while the bus cycles zero on
  /// the period's schedule; false: not confirmed, or a stop request came meanwhile.
  bool confirm_start_move(const std::string& plan, std::int64_t period);
  /// During the bring-up (not real-time): a stop request ends it, quick stop to every drive
  /// in this cycle's write, RunNotStarted thrown (the stop sequence follows, build()).
  void stop_if_requested(std::int64_t now, const char* where);

  // ----- phases.hpp -------------------------------------------------------------------------
  std::vector<double> last_outside;
  std::vector<bool> ever_inside;
  std::uint32_t last_faults = 0;
  int last_stale = 0;  // valid measurements the kernel did not use in the last cycle
  /// Each measurement's health over the loop's cycles (sized before the loop: RunResult::measurements).
  std::vector<MeasurementHealthCounter> health;
  double t_now = 0;  // this cycle's time (s), set by read()
  bool read(double t, std::int64_t now);
  void control(double t, double step_dt);
  bool write(bool zero);

  // ----- stop.hpp ---------------------------------------------------------------------------
  enum class Stopping : std::uint8_t { no, ramp, quick };
  Stopping stopping = Stopping::no;
  bool stop_done = false;  // the stop is complete: the loop ends after this cycle's write
  int stop_seen = 0;       // stop requests seen so far
  bool stop_by_command = false;
  int stop_signo = 0;  // the signal of the first request (0: a request without a signal)
  double stop_t0 = 0;  // the ramp's start: the last command before it
  VectorA stop_from = VectorA::Zero(), last_cmd = VectorA::Zero();
  bool stop_requested_now() const;  // any thread: a stop request is there
  void poll_stop();                 // at the cycle boundary (write()): new requests
  void begin_stop(bool quick);      // a ramp to zero or quick stop, from this cycle on
  void stop_command(bool zero);     // write(): the command during a stop, and its end
  void stop_note();                 // finish(): how the run was stopped
  std::string stop_by() const;      // "signal (SIGTERM)", "command (mode stop)", "request"

  // ----- progress.hpp -----------------------------------------------------------------------
  double next_progress = 0, printed_t = -1;
  bool progress_tty = ::isatty(2) == 1;
  bool progress_due(double t) const;
  void progress(const Values& v, long long overruns, bool last);

  // ----- rows.hpp ---------------------------------------------------------------------------
  static void column_names(RunResult& r, const std::vector<int>& subset);
  void row(double t, Values& out) const;
  void finish();
  void explain_commanded_references();

  // ----- commands.hpp -----------------------------------------------------------------------
  LoopMode mode = LoopMode::run;
  VectorY target_rates = VectorY::Constant(std::numeric_limits<double>::infinity());
  // References changed by command: when last (s of simulated time, -1: never) and the
  // target before the first change (for the summary's explanation, finish()).
  std::array<double, ny> reference_commanded_at = filled(-1.0);
  VectorY reference_before = VectorY::Zero();
  static std::array<double, ny> filled(double v) {
    std::array<double, ny> a{};
    a.fill(v);
    return a;
  }
  mutable std::shared_ptr<ParameterModelCheck<Task>> model_check;  // the telemetry's, if any (loop_layout())
  void apply(const LoopCommand& c, double t);
  LoopLayout loop_layout() const;

 private:
  void build(OpenHardware open, const std::function<void(LoopCore&)>& before_hardware);
};

}  // namespace tasc::loop
