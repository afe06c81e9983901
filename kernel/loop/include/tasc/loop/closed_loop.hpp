// ClosedLoop<Task>: the kernel of a compiled task on a robot behind hal::RobotHardware (see
// simulation.hpp): the built-in `sim` backend, or the one a hal configuration names (e.g.
// CiA 402 drives over SocketCAN). The simulated world (tasc::sim::SimulatedWorld) stays in
// this process and its sensors are computed from the positions read from the hardware; the
// cart pose is the hardware's wheel odometry.
//
// This header's one job is to compose the loop's jobs (core.hpp lists them): build the
// world, the kernel and the logging, bring the hardware up, and run the cycles, back to
// back (run_fast) or paced by the periodic runner (run_realtime).
//
// One cycle, the same in both modes (phases.hpp): read (hardware, chi_q, the world's
// sensors), compute (TaskKernel::step), write (the commands; zero after a runner fault).
// The watchdog's zero command is RobotHardware::request_stop() (lock-free, any thread).
// run_fast() runs the cycles back to back on the calling thread and logs directly;
// run_realtime() hands them to tasc::realtime::PeriodicRunner at `rate` in real time and
// logs through the runner's ring on a separate, non-real-time thread.
#pragma once

#include <tasc/loop/bring_up.hpp>
#include <tasc/loop/commands.hpp>
#include <tasc/loop/core.hpp>
#include <tasc/loop/kernel_defaults.hpp>
#include <tasc/loop/log.hpp>
#include <tasc/loop/logger.hpp>
#include <tasc/loop/phases.hpp>
#include <tasc/loop/progress.hpp>
#include <tasc/loop/rows.hpp>
#include <tasc/loop/stop.hpp>
#include <tasc/names.hpp>
#include <tasc/realtime/periodic_runner.hpp>
#include <tasc/sim/world.hpp>
#include <tasc/task_kernel.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace tasc::loop {

/// The kernel defaults of a run: the estimated chi_u by name (`--estimate`), the gains by
/// name, the estimator's measurement std (the world's noise, at least 0.1 tolerance), the
/// period and the longest stall (kMaxStallSeconds).
template <class Task>
KernelDefaults kernel_defaults(const RunSettings& s) {
  KernelDefaults d;
  d.gains = s.gains;
  d.max_joint_velocity = s.limits.joint_velocity;
  d.max_joint_acceleration = s.limits.joint_acceleration;
  d.max_wheel_velocity = s.limits.wheel_velocity;
  d.max_wheel_acceleration = s.limits.wheel_acceleration;
  if (!s.limits.actuators.empty()) {
    d.actuator_velocity.assign(static_cast<size_t>(Task::na), 0.0);
    d.actuator_acceleration.assign(static_cast<size_t>(Task::na), 0.0);
    for (const auto& [name, a] : s.limits.actuators) {
      int j = 0;
      try {
        j = actuator_index<Task>(name);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("run: limits: ") + e.what());
      }
      d.actuator_velocity[static_cast<size_t>(j)] = a.velocity;
      d.actuator_acceleration[static_cast<size_t>(j)] = a.acceleration;
    }
  }
  d.estimated = names::uncertainty_subset(Task::info(), s.estimate, "run: --estimate");
  d.measurement_std = std::max(s.noise, 0.1);
  d.period = 1.0 / s.rate;
  // A cycle after a stall integrates the periods it missed (the references, the
  // estimator's process noise, the acceleration limit); a stall of the whole loop
  // longer than kMaxStallSeconds is a kernel fault (period). Not tighter: a loaded
  // machine without real-time rights stalls for tens of milliseconds.
  d.max_period_ratio = std::max(10.0, LoopCore<Task>::kMaxStallSeconds * s.rate);
  return d;
}

template <class Task>
LoopCore<Task>::LoopCore(const RunSettings& settings, OpenHardware open,
                         const std::function<void(LoopCore&)>& before_hardware)
    : s(settings) {
  try {
    build(open, before_hardware);
  } catch (RunNotStarted& e) {
    e.stop_sequence_ok = !hw || hw->safe_stop();
    throw;
  } catch (...) {
    if (hw) hw->safe_stop();
    throw;
  }
}

template <class Task>
void LoopCore<Task>::build(OpenHardware open, const std::function<void(LoopCore&)>& before_hardware) {
  const auto& info = Task::info();
  result.task = info.name;
  dt = 1.0 / s.rate;

  // The world: true chi_u, teaching, the start, the sensors.
  world = std::make_unique<sim::SimulatedWorld<Task>>(world_settings(s));
  targets = world->targets();
  const VectorQ q_start = world->start();

  // The kernel's settings (the kernel itself once the hardware is attached, below).
  KernelDefaults defaults = kernel_defaults<Task>(s);
  subset = defaults.estimated;

  // Logging, preallocated.
  column_names(result, subset);
  columns = static_cast<int>(result.columns.size());
  cycles = static_cast<int>(std::llround(s.seconds * s.rate));
  decimation = std::max(1, static_cast<int>(std::llround(s.rate / s.log_rate)));
  result.data.reserve(static_cast<size_t>(cycles / decimation + 2) * result.columns.size());
  last_outside.assign(ny, 0.0);
  ever_inside.assign(ny, false);
  drive_cmd.assign(static_cast<size_t>(na), 0.0);
  health.assign(static_cast<size_t>(nz), MeasurementHealthCounter{});

  attach_hardware(open);
  // The kernel, with each actuator's velocity limit at most its drive's own (a drive that
  // clamps one axis alone would bend the motion; the kernel scales them all together).
  lower_to_drive_limits(defaults);
  const typename Kernel::Settings ks = kernel_settings<Task>(defaults);
  kernel = std::make_unique<Kernel>(ks);
  if (before_hardware) before_hardware(*this);
  start_hardware(q_start, ks);
  q = sim::chi_q_from_hardware<Task>(*hw, world->free(), &drive_of);
  if (!world->measure_now(q, in.z, in.valid))
    throw std::runtime_error("run: the true features cannot be computed");
  VectorF f_guess = world->true_features();
  // The kernel starts from what it can compute with its model (nominal chi_u).
  Task::features_direct(P, q, u_nominal, f_guess);
  // Constant references (the study's): the taught targets from the first cycle on.
  if (!kernel->start(q, f_guess, targets))
    throw std::runtime_error("run: the kernel cannot resolve chi_f at the start");
  kernel->references().set_target(targets);
  // The world measures from the first cycle on; on a bus its time starts now.
  for (auto& w : world_sources) w->arm(monotonic ? clock.now_ns() : std::int64_t{0});
  started = true;
  if (model_check) model_check->set_start(q, kernel->feature_estimate(), kernel->uncertainty_estimate());
}

template <class Task>
class ClosedLoop {
 public:
  using Core = LoopCore<Task>;
  using Kernel = TaskKernel<Task>;
  static constexpr int kMaxColumns = Core::kMaxColumns;
  static constexpr double kMaxStallSeconds = Core::kMaxStallSeconds;
  using OpenHardware = typename Core::OpenHardware;

  explicit ClosedLoop(const RunSettings& s, OpenHardware open = nullptr) : s_(s), open_(open) {
    if ((!s.hal_config.empty() || s.hal) && !open)
      throw std::invalid_argument("run: this build of the loop has no hal configuration support (--hal)");
    if (!(s.rate > 0) || !(s.seconds > 0) || !(s.log_rate > 0))
      throw std::invalid_argument("run: rate, seconds and log rate must be > 0");
    if (s.log_rate > s.rate) throw std::invalid_argument("run: log rate above the control rate");
    if (!(s.watchdog_deadline >= 0)) throw std::invalid_argument("run: the watchdog deadline must be >= 0");
    if (s.telemetry && !s.realtime)
      throw std::invalid_argument("run: telemetry (--dds) needs the real-time loop (not --fast)");
  }

  RunResult run() { return s_.realtime ? run_realtime() : run_fast(); }

  /// The simulated time as fast as possible (RunSettings::realtime = false).
  RunResult run_fast() {
    Core w(s_, open_);
    w.result.cycles = w.cycles + 1;
    for (int k = 0; k <= w.cycles; ++k) {
      const double t = k * w.dt;
      if (!w.read(t, w.sim_time_ns(t)))
        throw std::runtime_error(w.hw_ok ? "run: the true features cannot be computed"
                                         : "run: hardware: " + w.hw->fault().text());
      w.control(t, w.dt);
      if (!w.write(false)) throw std::runtime_error("run: hardware: " + w.hw->fault().text());
      // The row after the write: the commands as written (zero, or a stop's ramp).
      const bool last = k == w.cycles || w.stop_done;
      const bool due = w.progress_due(t) || last;
      if (k % w.decimation == 0 || last || due) w.row(t, row_);
      if (k % w.decimation == 0 || last)
        w.result.data.insert(w.result.data.end(), row_.begin(), row_.begin() + w.columns);
      if (due) w.progress(row_, -1, last);
      if (w.stop_done) {
        w.result.cycles = k + 1;
        break;
      }
    }
    w.stop_hardware();
    w.finish();
    return std::move(w.result);
  }

  /// Paced in real time by the periodic runner (RunSettings::realtime = true). Hooks mark
  /// the real-time section of each cycle (tests: allocation counting, RealtimeSanitizer).
  template <class Hooks = realtime::DefaultCycleHooks>
  RunResult run_realtime() {
    realtime::RunnerSettings rs;
    rs.period_ns = static_cast<std::int64_t>(std::llround(1e9 / s_.rate));
    rs.overrun = s_.overrun;
    rs.ring_capacity = s_.ring_capacity;
    rs.io_deadline_ns = static_cast<std::int64_t>(std::llround(s_.watchdog_deadline * 1e9));
    rs.rt = s_.rt;
    rs.rt.warn = false;  // said below, through the run's log
    std::unique_ptr<Cycle> app;
    std::unique_ptr<realtime::PeriodicRunner<Cycle, Hooks>> runner;
    // The real-time set-up (memory lock, prefault, threads), the telemetry's start, before the
    // hardware starts: the loop's first period then follows the start phase's last write by
    // one period, the bus never falls silent between them (LoopCore::hand_over()).
    auto w = std::make_unique<Core>(s_, open_, [&](Core& world) {
      rs.periods = static_cast<std::uint64_t>(world.cycles) + 1;  // periods 0..cycles, as in run_fast
      app = std::make_unique<Cycle>(world);
      runner = std::make_unique<realtime::PeriodicRunner<Cycle, Hooks>>(*app, rs);
      if (s_.telemetry) s_.telemetry->begin(world.loop_layout());
      runner->prepare();
      if (const std::string denied = runner->grant().denied(); s_.rt.warn && s_.rt.enabled && !denied.empty())
        log(LogLevel::warn, "running without part of the real-time set-up: %s%s", denied.c_str(),
            runner->grant().is_root ? "" : " (not root)");
      if (s_.require_rt) refuse_without_realtime(runner->grant());
    });

    // The non-real-time consumer: time-series rows from the ring, decimated by period.
    std::atomic<bool> consumer_failed{false}, producer_done{false};
    std::thread logger([&] {
      try {
        consume(*runner, *w, producer_done);
      } catch (...) {
        consumer_failed = true;
        runner->request_stop();
      }
    });
    try {
      runner->start_at(w->hand_over());
      // At once, on the loop's schedule: the bus must not fall silent between the loop's last
      // cycle and the stop sequence, neither while the logging thread drains the ring nor
      // while wait() joins the watchdog thread (it sleeps up to the I/O deadline).
      while (!runner->finished()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      w->stop_hardware();  // the cycle thread is done with the hardware
      runner->wait();
    } catch (...) {
      runner->request_stop();
      try {
        runner->wait();  // the cycle thread is off the hardware before it is stopped
      } catch (...) {
      }
      producer_done.store(true, std::memory_order_release);
      logger.join();
      w->hw->safe_stop();
      throw;
    }
    producer_done.store(true, std::memory_order_release);  // every record is in the ring
    logger.join();
    if (consumer_failed) throw std::runtime_error("run: the logging thread failed");

    const realtime::RunnerReport rep = runner->report();
    if (s_.telemetry) s_.telemetry->end(rep);
    w->result.cycles = static_cast<int>(rep.cycles);
    auto& rt = w->result.realtime;
    rt.enabled = true;
    rt.report = rep;
    bins(runner->latency(), rt.latency_bins);
    bins(runner->compute_time(), rt.compute_bins);
    w->finish();
    if (rep.faults) w->result.converged = false;
    return std::move(w->result);
  }

 private:
  using Row = typename Core::Row;

  // ----- the periodic runner's App -----------------------------------------------------------
  class Cycle {
   public:
    using State = Row;
    explicit Cycle(Core& w)
        : w_(w),
          commands_(w.s.telemetry ? w.s.telemetry->commands() : nullptr),
          applied_(w.s.telemetry ? w.s.telemetry->applied() : nullptr) {}

    bool read(const realtime::CycleTiming& t) { return w_.read(time(t), hw_time(t)); }
    void compute(const realtime::CycleTiming& t) {
      if (commands_)  // the cycle boundary: commands validated outside, applied whole
        while (const LoopCommand* c = commands_->front()) {
          w_.apply(*c, time(t));
          if (applied_) applied_->try_push(LoopCommandApplied{c->token, t.cycle});
          commands_->release();
        }
      w_.control(time(t), static_cast<double>(t.periods_elapsed) * w_.dt);
    }
    bool write(const realtime::CycleTiming& t) { return w_.write(t.faults != 0); }
    /// A stop on request is complete (stop.hpp): that cycle was the last.
    bool done() const noexcept { return w_.stop_done; }
    /// From the watchdog thread too: the hardware's lock-free stop request, honoured by
    /// this thread's next read() or write() (zero / quick stop until recover()).
    void command_zero() noexcept { w_.hw->request_stop(); }
    void snapshot(const realtime::CycleTiming& t, Row& r) const {
      r.period = t.period;
      w_.row(time(t), r.values);
      if (w_.s.telemetry) {
        r.f_hat = w_.kernel->feature_estimate();
        r.mode = w_.mode;
        r.z = w_.in.z;
        r.z_valid = w_.in.valid;
        r.z_age = w_.in.age;
      }
    }

   private:
    double time(const realtime::CycleTiming& t) const { return static_cast<double>(t.period) * w_.dt; }
    /// A bus gets the schedule's CLOCK_MONOTONIC time; a simulation the period's time.
    std::int64_t hw_time(const realtime::CycleTiming& t) const {
      return w_.monotonic ? t.scheduled_ns : w_.sim_time_ns(time(t));
    }
    Core& w_;
    realtime::SpscRing<LoopCommand>* commands_;
    realtime::SpscRing<LoopCommandApplied>* applied_;
  };

  /// RunSettings::require_rt: SCHED_FIFO and the memory lock granted, or the run does not
  /// start (before the hardware is opened: nothing is enabled, nothing moves).
  static void refuse_without_realtime(const realtime::RealtimeGrant& g) {
    std::string missing;
    if (!g.scheduler.granted)
      missing += "SCHED_FIFO " + g.scheduler.detail + " (" +
                 (g.scheduler.error.empty() ? "" : g.scheduler.error + "; ") +
                 "allow it: RLIMIT_RTPRIO, e.g. LimitRTPRIO=99 in the systemd unit, or run as root)";
    if (!g.memory_lock.granted)
      missing += std::string(missing.empty() ? "" : " and ") + "the memory lock (mlockall" +
                 (g.memory_lock.error.empty() ? "" : ": " + g.memory_lock.error) +
                 "; allow it: RLIMIT_MEMLOCK unlimited, e.g. LimitMEMLOCK=infinity in the systemd unit, or "
                 "CAP_IPC_LOCK)";
    if (missing.empty()) return;
    throw RunNotStarted(RunNotStarted::Reason::realtime_denied,
                        "run: --require-rt: not granted: " + missing + "; `tasc doctor` checks the set-up");
  }

  template <class H>
  static void bins(const H& h, std::vector<std::array<std::int64_t, 3>>& out) {
    out.clear();
    for (int i = 0; i < H::kBins; ++i)
      if (const auto n = h.bin_count(i))
        out.push_back({H::bin_lower(i), H::bin_upper(i), static_cast<std::int64_t>(n)});
  }

  RunSettings s_;
  OpenHardware open_ = nullptr;
  typename Core::Values row_{};
};

}  // namespace tasc::loop
