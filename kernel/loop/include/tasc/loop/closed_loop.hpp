// ClosedLoop<Task>: the kernel of a compiled task on a robot behind hal::RobotHardware (see
// simulation.hpp): the built-in `sim` backend, or the one a hal configuration names (e.g.
// CiA 402 drives over SocketCAN). The simulated sensors stay in this process and are
// computed from the positions read from the hardware; the cart pose is the hardware's
// wheel odometry.
//
// One cycle, the same in both modes:
//   read     RobotHardware::read(now) (a simulation integrates the time since the last
//            cycle), then the drives, the cart pose and the simulated sensors (blackouts)
//   compute  TaskKernel::step (resolve chi_f, estimate, control), convergence bookkeeping
//   write    RobotHardware::write(now, commands) (zero after a runner fault)
// The watchdog's zero command is RobotHardware::request_stop() (lock-free, any thread).
// run_fast() runs the cycles back to back on the calling thread and logs directly;
// run_realtime() hands them to tasc::realtime::PeriodicRunner at `rate` in real time and
// logs through the runner's ring on a separate, non-real-time thread.
#pragma once

#include <tasc/differential_drive.hpp>
#include <tasc/hal/hardware.hpp>
#include <tasc/hal/sim_backend.hpp>
#include <tasc/realtime/periodic_runner.hpp>
#include <tasc/simulated_sensors.hpp>
#include <tasc/task_kernel.hpp>
#include <tasc/teaching.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "hardware_setup.hpp"
#include "simulation.hpp"
#include "telemetry.hpp"

namespace tasc::loop {

/// The compiled task's model asked about a change of tunable parameters before it reaches
/// the loop (CommandModelCheck; the telemetry's thread, not real-time): from the latest
/// chi_q, chi_f estimate and chi_u estimate, with the candidate parameters, chi_f must
/// resolve (the kernel's FeatureResolver and settings, warm-started as the next cycle would
/// be), every L_f block must be regular, and the model outputs, the controller's
/// linearization and the actuator command of a solve must be finite: the checks whose
/// failure makes TaskKernel::step fault (and the fault latches for the rest of the run).
template <class Task>
class ParameterModelCheck final : public CommandModelCheck {
 public:
  using Kernel = TaskKernel<Task>;
  using VectorP = typename Task::VectorP;
  using VectorQ = typename Task::VectorQ;
  using VectorF = typename Task::VectorF;
  using VectorU = typename Task::VectorU;
  using VectorY = typename Task::VectorY;
  using VectorA = typename Kernel::VectorA;

  /// `subset`: the estimated chi_u coordinates, in LoopState::u_hat order; `index`: each
  /// tunable parameter's index into P, in LoopLayout::parameters order.
  ParameterModelCheck(const typename Kernel::Settings& ks, std::vector<int> subset, std::vector<int> index)
      : ks_(ks), subset_(std::move(subset)), index_(std::move(index)) {}

  /// The state the kernel started from, for the checks before the first published state
  /// (the telemetry, and with it this check, starts before the hardware and the kernel do).
  void set_start(const VectorQ& q, const VectorF& f, const VectorU& u) {
    std::lock_guard<std::mutex> lock(mutex_);
    q_start_ = q;
    f_start_ = f;
    u_start_ = u;
    started_ = true;
  }

  std::string check(const std::vector<double>& values, const LoopState* latest) override {
    std::lock_guard<std::mutex> lock(mutex_);  // the bridge's thread against set_start()
    if (!started_ && !latest) return "the loop has not started yet";
    if (values.size() != index_.size())
      return "the model check got " + std::to_string(values.size()) + " parameter values for " +
             std::to_string(index_.size());
    VectorP P = Task::default_parameters();
    for (size_t k = 0; k < index_.size(); ++k) P[index_[k]] = values[k];
    VectorQ q = q_start_;
    VectorF f = f_start_;
    VectorU u = u_start_;
    VectorY y_d = VectorY::Zero(), y = VectorY::Zero();
    if (latest && latest->nq == Task::nq && latest->nf == Task::nf && latest->ny == Task::ny &&
        latest->ne == static_cast<int>(subset_.size())) {
      for (int i = 0; i < Task::nq; ++i) q[i] = latest->q[static_cast<size_t>(i)];
      for (int i = 0; i < Task::nf; ++i) f[i] = latest->f_hat[static_cast<size_t>(i)];
      for (size_t k = 0; k < subset_.size(); ++k) u[subset_[k]] = latest->u_hat[k];
      for (int i = 0; i < Task::ny; ++i)
        y[i] = latest->y[static_cast<size_t>(i)], y_d[i] = latest->y_d[static_cast<size_t>(i)];
    }
    if (!std::isfinite(q.sum()) || !std::isfinite(f.sum()) || !std::isfinite(u.sum()))
      return "the latest state is not finite (the loop has faulted)";
    FeatureResolver<Task> resolver(ks_.resolution);
    const ResolutionResult r = resolver.resolve(P, q, u, f);
    if (!r.converged)
      return "the loops no longer resolve (feature resolution: residual " + number(r.residual) + " after " +
             std::to_string(r.iterations) + " iterations, tolerance " + number(ks_.resolution.tolerance) +
             ")";
    Task::loop_jacobians(P, q, f, u, l_, J_);
    if (!controller_.factor_loops(J_)) return "a loop Jacobian L_f becomes singular";
    Task::output_jacobians(P, q, f, y_model_, F_);
    if (!std::isfinite(y_model_.sum())) return "the model outputs are not finite";
    controller_.linearize(F_);
    controller_.update_actuation(P, q);
    if (!std::isfinite(controller_.A().sum()) || !std::isfinite(controller_.B().sum()))
      return "the controller's linearization is not finite";
    for (int i = 0; i < Task::ny; ++i) {
      const int m = Task::output_measurement[static_cast<size_t>(i)];
      const double yi = latest && m >= 0 ? y[i] : y_model_[i];
      rhs_[i] = ks_.gain[i] * (y_d[i] - yi);
    }
    if (!latest) rhs_.setZero();
    VectorA cmd = VectorA::Zero();
    controller_.solve(rhs_, ks_.output_weight, ks_.actuator_weight, cmd);
    if (!std::isfinite(cmd.sum())) return "the actuator command is not finite";
    return "";
  }

 private:
  static std::string number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
  }
  typename Kernel::Settings ks_;
  std::vector<int> subset_, index_;
  std::mutex mutex_;
  bool started_ = false;
  VectorQ q_start_ = VectorQ::Zero();
  VectorF f_start_ = VectorF::Zero();
  VectorU u_start_ = VectorU::Zero();
  TaskController<Task> controller_{ks_.controller};
  typename Task::VectorL l_;
  typename Task::LoopJacobians J_;
  typename Task::OutputJacobians F_;
  VectorY y_model_, rhs_;
};

template <class Task>
class ClosedLoop {
 public:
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
  /// estimated chi_u, faults.
  static constexpr int kMaxColumns = 2 + 3 * ny + nq + na + nu;
  /// The longest stall of the loop the kernel integrates over (s); a longer one is a fault.
  static constexpr double kMaxStallSeconds = 1.0;

  /// Opens the hardware for the run; nullptr: only the built-in sim backend.
  using OpenHardware = std::unique_ptr<hal::RobotHardware> (*)(const RunSettings&, const RobotLayout&);

  explicit ClosedLoop(const RunSettings& s, OpenHardware open = nullptr) : s_(s), open_(open) {
    if (!s.hal_config.empty() && !open)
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
    World w(s_, open_);
    for (int k = 0; k <= w.cycles; ++k) {
      const double t = k * w.dt;
      if (!w.read(t, w.sim_time_ns(t)))
        throw std::runtime_error(w.hw_ok ? "run: the true features cannot be computed"
                                         : "run: hardware: " + w.hw->fault().text());
      w.control(t, w.dt);
      const bool due = w.progress_due(t) || k == w.cycles;
      if (k % w.decimation == 0 || k == w.cycles || due) w.row(t, row_);
      if (k % w.decimation == 0 || k == w.cycles)
        w.result.data.insert(w.result.data.end(), row_.begin(), row_.begin() + w.columns);
      if (due) w.progress(row_, -1, k == w.cycles);
      if (!w.write(false)) throw std::runtime_error("run: hardware: " + w.hw->fault().text());
    }
    w.result.cycles = w.cycles + 1;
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
    std::unique_ptr<Cycle> app;
    std::unique_ptr<realtime::PeriodicRunner<Cycle, Hooks>> runner;
    // The real-time set-up (memory lock, prefault, threads), the telemetry's start, before the
    // hardware starts: the loop's first period then follows the start phase's last write by
    // one period, the bus never falls silent between them (World::hand_over()).
    auto w = std::make_unique<World>(s_, open_, [&](World& world) {
      rs.periods = static_cast<std::uint64_t>(world.cycles) + 1;  // periods 0..cycles, as in run_fast
      app = std::make_unique<Cycle>(world);
      runner = std::make_unique<realtime::PeriodicRunner<Cycle, Hooks>>(*app, rs);
      if (s_.telemetry) s_.telemetry->begin(world.loop_layout());
      runner->prepare();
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
  // ----- the simulated cell and the kernel, built before the first cycle --------------------
  struct World {
    /// before_hardware: called once the kernel and the logging are set up, right before the
    /// hardware starts (run_realtime: the runner's set-up). A failure after the hardware
    /// started stops it (safe_stop) before the exception leaves.
    World(const RunSettings& settings, OpenHardware open,
          const std::function<void(World&)>& before_hardware = {})
        : s(settings) {
      try {
        build(open, before_hardware);
      } catch (...) {
        if (hw) hw->safe_stop();
        throw;
      }
    }

    const RunSettings& s;
    VectorP P = Task::default_parameters();
    VectorU u_nominal = Kernel::nominal_uncertainty(), u_true = Kernel::nominal_uncertainty();
    std::vector<int> free, subset;
    VectorY targets;
    std::unique_ptr<hal::RobotHardware> hw;
    hal::MonotonicClock clock;
    bool monotonic = false;          // the hardware runs on CLOCK_MONOTONIC (a bus), else on simulated time
    bool hw_ok = true;               // the last hardware read succeeded
    std::int64_t now_ns = 0;         // the time of this cycle's read, for its write
    std::int64_t last_write_ns = 0;  // the start phase's last hardware write (CLOCK_MONOTONIC; a bus)
    std::unique_ptr<SimulatedSensors<Task>> sensors;
    std::vector<std::vector<bool>> blind;
    std::unique_ptr<Kernel> kernel;
    bool started = false;  // the kernel has started (World's construction is complete)
    mutable std::shared_ptr<ParameterModelCheck<Task>>
        model_check;  // the telemetry's, if any (loop_layout())
    typename Kernel::Inputs in;
    VectorA cmd = VectorA::Zero();
    std::vector<double> drive_cmd;
    VectorQ q;
    typename Task::VectorL l;
    std::vector<double> last_outside;
    std::vector<bool> ever_inside;
    double dt = 0;
    int cycles = 0, decimation = 1, columns = 0;
    RunResult result;

    static RobotLayout layout() {
      RobotLayout rl;
      rl.task = Task::info().name;
      for (int j = 0; j < nq; ++j)
        if (!TaskController<Task>::is_cart_coordinate(j)) ++rl.joints;
      rl.cart = Task::has_differential_drive;
      if constexpr (Task::has_differential_drive) {
        const VectorP P = Task::default_parameters();
        rl.wheel_radius = Task::wheel_radius(P);
        rl.track = Task::track(P);
      }
      return rl;
    }

    /// The hardware's time of the simulated time t (the sim backend advances by differences).
    std::int64_t sim_time_ns(double t) const { return static_cast<std::int64_t>(std::llround(t * 1e9)); }

    /// Opens, configures and activates the hardware and brings it to the start pose: a
    /// simulation is put there, real drives are moved there (a joint-space move at half
    /// the kernel's velocity limits). The cart's odometry starts at the start pose.
    void start_hardware(OpenHardware open, const VectorQ& q_start, const typename Kernel::Settings& ks) {
      const RobotLayout rl = layout();
      // Without a loader only the built-in simulation (and no yaml or bus code is linked).
      hw = open ? open(s, rl)
                : std::make_unique<hal::SimBackend>(hal::SimulatedRobotConfig{.joints = rl.joints,
                                                                              .cart = rl.cart,
                                                                              .wheel_radius = rl.wheel_radius,
                                                                              .track = rl.track});
      result.hardware.config = s.hal_config;
      monotonic = hw->needs_monotonic_time();
      result.hardware.backend = monotonic ? "socketcan" : "sim";
      const int nd = hw->drive_count();
      if (nd != na)
        throw std::invalid_argument("run: the hardware has " + std::to_string(nd) + " drives, the task " +
                                    std::to_string(na) + " commands");
      if (!hw->configure() || !hw->activate())  // each stops the drives itself on a failure
        throw std::runtime_error("run: the hardware did not start: " + hw->fault().text());
      const std::int64_t t0 = monotonic ? clock.now_ns() : 0;
      const std::int64_t period = static_cast<std::int64_t>(std::llround(1e9 / s.rate));
      const std::vector<double> zero(static_cast<size_t>(nd), 0.0);
      // A failure in the start phase: this cycle's write (quick stop once in error) first.
      const auto fail = [&](std::int64_t now, const std::string& what) {
        hw->write(now, zero);
        throw std::runtime_error(what);
      };
      last_write_ns = t0;  // activate() cycled until now
      if (!hw->read(t0)) fail(t0, "run: hardware: " + hw->fault().text());
      std::vector<double> target(static_cast<size_t>(nd), 0.0);
      for (size_t k = 0; k < free.size(); ++k) target[k] = q_start[free[k]];
      if (!hw->set_initial_positions(target)) {
        for (int j = static_cast<int>(free.size()); j < nd; ++j)  // the wheels stay where they are
          target[static_cast<size_t>(j)] = hw->drive(j).position;
        hal::MoveSettings m;
        m.period_ns = static_cast<std::int64_t>(std::llround(1e9 / s.rate));
        for (int j = 0; j < nd; ++j) m.max_velocity[static_cast<size_t>(j)] = 0.5 * ks.max_velocity[j];
        std::string error;
        if (!hal::move_drives_to(*hw, clock, target, m, error, &last_write_ns))
          throw std::runtime_error("run: moving to the start pose: " + error);  // it wrote zero / quick stop
        result.hardware.start_move_seconds = static_cast<double>(clock.now_ns() - t0) * 1e-9;
      }
      // A bus answers each SYNC a little later: cycle (zero) until a fresh reading of every
      // drive, on the period's schedule (a bus: every cycle writes, SYNC and heartbeat go on).
      for (int k = 0;; ++k) {
        now_ns = 0;
        if (monotonic)  // the schedule's time, as the loop's; missed periods skipped, no burst
          clock.sleep_until_ns(now_ns =
                                   hal::skip_missed_periods(last_write_ns + period, clock.now_ns(), period));
        if (!hw->read(now_ns)) fail(now_ns, "run: hardware: " + hw->fault().text());
        bool fresh = true;
        for (int j = 0; j < nd; ++j) fresh = fresh && hw->drive(j).valid;
        if (fresh && !monotonic) break;
        if (!fresh && k == 50) fail(now_ns, "run: the hardware gave no valid drive positions in 50 periods");
        hw->write(now_ns, zero);
        last_write_ns = now_ns;
        if (fresh) break;
        if (!monotonic) clock.sleep_ns(period);
      }
      if constexpr (Task::has_differential_drive) {
        const auto wp = world_pose_from_cart_coordinates(q_start[Task::drive_x], q_start[Task::drive_y],
                                                         q_start[Task::drive_psi]);
        if (!hw->set_cart_pose(wp[0], wp[1], wp[2], now_ns))
          throw std::runtime_error("run: the hardware has no valid wheel positions for the cart's odometry");
      }
    }

    /// Right before the loop's first cycle (run_realtime): its time on CLOCK_MONOTONIC, one
    /// period after the start phase's last write; 0 (one period from now) without a bus. If
    /// the set-up after that write (the kernel's start) took longer than a period, one more
    /// zero cycle goes out now, so that the bus never falls silent for more than a period
    /// plus the kernel's start.
    std::int64_t hand_over() {
      if (!monotonic) return 0;
      const std::int64_t period = static_cast<std::int64_t>(std::llround(1e9 / s.rate));
      if (const std::int64_t now = clock.now_ns(); now >= last_write_ns + period) {
        std::fill(drive_cmd.begin(), drive_cmd.end(), 0.0);
        const bool ok = hw->read(now);
        hw->write(now, drive_cmd);  // zero, or quick stop after a fault
        last_write_ns = now;
        if (!ok) throw std::runtime_error("run: hardware: " + hw->fault().text());
      }
      return last_write_ns + period;
    }

    /// After the last cycle (not real-time): the drives stopped (safe_stop: for a bus quick
    /// stop, disable voltage, heartbeat consumers off and the configured NMT state, after a
    /// fault too), the last readings kept.
    void stop_hardware() {
      for (int i = 0; i < hw->drive_count(); ++i)
        result.hardware.drive_positions.push_back(hw->drive(i).position);
      if (hw->fault().active) result.hardware.fault = hw->fault().text();
      hw->safe_stop();
    }

    void build(OpenHardware open, const std::function<void(World&)>& before_hardware) {
      const auto& info = Task::info();
      result.task = info.name;
      dt = 1.0 / s.rate;

      // The true world: nominal uncertainty plus small constant disturbances.
      std::mt19937_64 rng(s.seed);
      std::uniform_real_distribution<double> unit(-1.0, 1.0);
      for (int i = 0; i < nu; ++i) u_true[i] += s.disturbance * unit(rng);
      for (const auto& [name, value] : s.uncertainty) {
        int k = -1;
        for (int i = 0; i < nu; ++i)
          if (name == info.uncertainty[static_cast<size_t>(i)].name) k = i;
        if (k < 0) throw std::invalid_argument("run: no uncertainty coordinate named '" + name + "'");
        u_true[k] = u_nominal[k] + value;
      }

      // Teaching in the true world: the first loop's features at the desired pose.
      VectorQ q_nominal;
      for (int i = 0; i < nq; ++i) q_nominal[i] = info.robot[static_cast<size_t>(i)].nominal;
      Eigen::Matrix<double, 6, 1> teach_f = Eigen::Matrix<double, 6, 1>::Zero();
      const auto& g0 = info.feature_groups[0];
      std::map<std::string, double> teach_values = s.teach;
      if (teach_values.empty()) teach_values[std::string(g0.name) + ".z"] = -0.005;
      for (const auto& [name, value] : teach_values) {
        int k = -1;
        for (int j = 0; j < 6; ++j)
          if (name == info.feature[static_cast<size_t>(g0.offset + j)].name) k = j;
        if (k < 0)
          throw std::invalid_argument("run: --teach names '" + name +
                                      "', which is not a coordinate of the taught loop '" +
                                      info.loops[0].name + "'");
        const auto& c = info.feature[static_cast<size_t>(g0.offset + k)];
        if (const std::string e = SettingRange{c.min, c.max, false, "m or rad"}.check(value); !e.empty())
          throw std::invalid_argument("run: teach " + name + ": " + e + " (the range of '" + c.name + "')");
        teach_f[k] = value;
      }
      for (int j = 0; j < nq; ++j)
        if (!TaskController<Task>::is_cart_coordinate(j)) free.push_back(j);
      const TeachingResult<Task> taught = tasc::teach<Task>(P, q_nominal, u_true, 0, teach_f, free);
      if (!taught.ok)
        throw std::runtime_error("run: teaching failed (the desired pose is not reachable; residual " +
                                 std::to_string(taught.residual) + ")");
      for (int i = 0; i < ny; ++i) {
        const int m = Task::output_measurement[static_cast<size_t>(i)];
        targets[i] = m >= 0 ? taught.z[m] : 0.0;
      }

      // The start: away from the goal.
      VectorQ q_start = taught.q;
      if (!s.start_offset.empty()) {
        if (static_cast<int>(s.start_offset.size()) != nq)
          throw std::invalid_argument("run: the start offset needs " + std::to_string(nq) + " values");
        for (int i = 0; i < nq; ++i) q_start[i] += s.start_offset[static_cast<size_t>(i)];
      } else {
        const double arm[6] = {0.06, -0.08, 0.1, 0.05, -0.08, 0.1};
        int a = 0;
        for (int i = 0; i < nq; ++i)
          if (!TaskController<Task>::is_cart_coordinate(i)) q_start[i] += arm[a++ % 6];
        if constexpr (Task::has_differential_drive) {
          q_start[Task::drive_x] += 0.15;
          q_start[Task::drive_y] += 0.1;
          q_start[Task::drive_psi] += 0.1;
        }
      }

      // Sensors.
      VectorZ noise_std = VectorZ::Zero();
      for (int i = 0; i < nz; ++i)
        noise_std[i] = s.noise * info.measurements[static_cast<size_t>(i)].tolerance;
      sensors = std::make_unique<SimulatedSensors<Task>>(P, u_true, noise_std, s.seed + 1);
      blind.assign(s.blackouts.size(), std::vector<bool>(nz, false));
      for (size_t b = 0; b < s.blackouts.size(); ++b)
        for (const auto& name : s.blackouts[b].measurements) {
          bool any = false;
          for (int i = 0; i < nz; ++i) {
            const std::string m = info.measurements[static_cast<size_t>(i)].name;
            if (m == name || m.rfind(name + ".", 0) == 0) blind[b][static_cast<size_t>(i)] = any = true;
          }
          if (!any)
            throw std::invalid_argument("run: blackout names '" + name + "', which matches no measurement");
        }

      // The kernel.
      typename Kernel::Settings ks;
      ks.gain.setConstant(2.0);
      for (const auto& [name, kp] : s.gains) ks.gain[output_index(name)] = kp;
      for (int j = 0; j < na; ++j) {
        const bool wheel = Task::has_differential_drive && j >= na - 2;
        ks.max_velocity[j] = wheel ? 5.0 : 1.0;
        ks.max_acceleration[j] = wheel ? 20.0 : 10.0;
      }
      subset = estimated_subset(s);
      ks.estimate = !subset.empty();
      ks.estimated_count = static_cast<int>(subset.size());
      for (size_t k = 0; k < subset.size(); ++k) ks.estimated[k] = subset[k];
      ks.estimator.initial_std = 0.02;  // prior: a few cm / degrees of calibration error
      ks.nominal_period = dt;
      // A cycle after a stall integrates the periods it missed (the references, the
      // estimator's process noise, the acceleration limit); a stall of the whole loop
      // longer than kMaxStallSeconds is a kernel fault (period). Not tighter: a loaded
      // machine without real-time rights stalls for tens of milliseconds.
      ks.max_period_ratio = std::max(10.0, kMaxStallSeconds * s.rate);
      for (int i = 0; i < nz; ++i)
        ks.estimator.measurement_std[i] =
            std::max(noise_std[i], 0.1 * info.measurements[static_cast<size_t>(i)].tolerance);
      kernel = std::make_unique<Kernel>(ks);

      // Logging, preallocated.
      column_names(result, subset);
      columns = static_cast<int>(result.columns.size());
      cycles = static_cast<int>(std::llround(s.seconds * s.rate));
      decimation = std::max(1, static_cast<int>(std::llround(s.rate / s.log_rate)));
      result.data.reserve(static_cast<size_t>(cycles / decimation + 2) * result.columns.size());
      last_outside.assign(ny, 0.0);
      ever_inside.assign(ny, false);
      drive_cmd.assign(static_cast<size_t>(na), 0.0);

      if (before_hardware) before_hardware(*this);
      start_hardware(open, q_start, ks);
      q = read_q(*hw, free);
      if (!sensors->measure(q, in.z, in.valid))
        throw std::runtime_error("run: the true features cannot be computed");
      VectorF f_guess = sensors->true_features();
      // The kernel starts from what it can compute with its model (nominal chi_u).
      Task::features_direct(P, q, u_nominal, f_guess);
      // Constant references (the study's): the taught targets from the first cycle on.
      if (!kernel->start(q, f_guess, targets))
        throw std::runtime_error("run: the kernel cannot resolve chi_f at the start");
      kernel->references().set_target(targets);
      started = true;
      if (model_check) model_check->set_start(q, kernel->feature_estimate(), kernel->uncertainty_estimate());
    }

    // ----- the cycle's phases (no allocation) ----------------------------------------------------
    /// The hardware takes in its feedback up to `now` (a simulation integrates its last
    /// command up to it), then drives and sensors are read at time t. False if the
    /// hardware read failed (hw_ok) or the true features cannot be computed.
    bool read(double t, std::int64_t now) {
      now_ns = now;
      hw_ok = hw->read(now);
      q = read_q(*hw, free);
      if (!sensors->measure(q, in.z, in.valid)) return false;
      for (size_t b = 0; b < s.blackouts.size(); ++b)
        if (t >= s.blackouts[b].from && t < s.blackouts[b].to)
          for (int i = 0; i < nz; ++i)
            if (blind[b][static_cast<size_t>(i)]) in.valid[static_cast<size_t>(i)] = false, in.z[i] = 0;
      in.q = q;
      return hw_ok;
    }

    void control(double t, double step_dt) {
      const auto report = kernel->step(in, step_dt, cmd);
      result.faults |= report.faults;
      last_faults = report.faults;
      result.max_loop_residual = std::max(result.max_loop_residual, report.resolution.residual);
      Task::loop_constraints(P, q, sensors->true_features(), u_true, l);
      result.max_true_loop_residual = std::max(result.max_true_loop_residual, l.cwiseAbs().maxCoeff());
      const auto& info = Task::info();
      for (int i = 0; i < ny; ++i) {
        const int m = Task::output_measurement[static_cast<size_t>(i)];
        const bool inside = m >= 0 && in.valid[static_cast<size_t>(m)] &&
                            std::abs(in.z[m] - targets[i]) <= info.outputs[static_cast<size_t>(i)].tolerance;
        if (!inside) last_outside[static_cast<size_t>(i)] = t;
        if (inside) ever_inside[static_cast<size_t>(i)] = true;
      }
    }

    /// Zero unless running (a fault, mode hold or stop). False if the hardware refused the
    /// command (it is in error: zero / quick stop went out).
    bool write(bool zero) {
      if (zero || mode != LoopMode::run) cmd.setZero();
      for (int j = 0; j < na; ++j) drive_cmd[static_cast<size_t>(j)] = cmd[j];
      return hw->write(now_ns, drive_cmd);
    }

    /// Progress (not real-time: the fast loop or the logging thread): a line on stderr every
    /// progress_interval of simulated time, rewritten in place on a terminal.
    bool progress_due(double t) const { return s.progress_interval > 0 && t + 1e-9 >= next_progress; }
    void progress(const std::array<double, kMaxColumns>& v, long long overruns, bool last) {
      if (!(s.progress_interval > 0)) return;
      const double t = v[0];
      if (last && t == printed_t) {  // the last line is out already: end it on a terminal
        if (progress_tty) std::fputc('\n', stderr);
        return;
      }
      printed_t = t;
      next_progress = (std::floor(t / s.progress_interval + 1e-9) + 1) * s.progress_interval;
      const auto& info = Task::info();
      double worst = -1;
      int worst_i = -1, seen = 0, inside = 0;
      for (int i = 0; i < ny; ++i) {
        if (v[static_cast<size_t>(3 + 3 * i)] == 0) continue;  // not valid: not seen
        ++seen;
        const double tol = info.outputs[static_cast<size_t>(i)].tolerance;
        const double e = std::abs(v[static_cast<size_t>(1 + 3 * i)] - v[static_cast<size_t>(2 + 3 * i)]) /
                         (tol > 0 ? tol : 1.0);
        if (e <= 1) ++inside;
        if (e > worst) worst = e, worst_i = i;
      }
      char over[48] = "";
      if (overruns >= 0) std::snprintf(over, sizeof over, ", %lld overruns", overruns);
      const auto faults = static_cast<unsigned>(v[static_cast<size_t>(columns - 1)]);
      char fault[32] = "";
      if (faults) std::snprintf(fault, sizeof fault, ", FAULTS 0x%x", faults);
      std::fprintf(stderr, "%sprogress: t %6.2f / %.2f s, %2d of %d outputs within tolerance (%d seen)",
                   progress_tty ? "\r" : "", t, s.seconds, inside, ny, seen);
      if (worst_i >= 0)
        std::fprintf(stderr, ", worst %s at %.3g x tolerance",
                     info.outputs[static_cast<size_t>(worst_i)].name, worst);
      std::fprintf(stderr, "%s%s%s", over, fault, progress_tty && !last ? "\x1b[K" : "\n");
      if (progress_tty && last) std::fputc('\n', stderr);
      std::fflush(stderr);
    }
    double next_progress = 0, printed_t = -1;
    bool progress_tty = ::isatty(2) == 1;

    /// One time-series row at time t into `out` (columns values).
    void row(double t, std::array<double, kMaxColumns>& out) const {
      int c = 0;
      out[c++] = t;
      for (int i = 0; i < ny; ++i) {
        const int m = Task::output_measurement[static_cast<size_t>(i)];
        const bool valid = m >= 0 && in.valid[static_cast<size_t>(m)];
        out[c++] = m >= 0 ? in.z[m] : kernel->model_outputs()[i];
        out[c++] = kernel->references().position()[i];
        out[c++] = valid ? 1.0 : 0.0;
      }
      for (int i = 0; i < nq; ++i) out[c++] = q[i];
      for (int j = 0; j < na; ++j) out[c++] = cmd[j];
      for (int k : subset) out[c++] = kernel->uncertainty_estimate()[k];
      out[c++] = static_cast<double>(last_faults);
    }

    void finish() {
      const auto& info = Task::info();
      result.seconds = s.seconds;
      result.converged = result.faults == 0;
      for (int i = 0; i < ny; ++i) {
        OutputSummary o;
        o.name = info.outputs[static_cast<size_t>(i)].name;
        o.unit = info.outputs[static_cast<size_t>(i)].unit;
        o.tolerance = info.outputs[static_cast<size_t>(i)].tolerance;
        o.reference = targets[i];
        const int m = Task::output_measurement[static_cast<size_t>(i)];
        o.final = m >= 0 ? in.z[m] : kernel->model_outputs()[i];
        o.error = o.final - o.reference;
        const bool valid = m < 0 || in.valid[static_cast<size_t>(m)];
        o.converged = valid && std::abs(o.error) <= o.tolerance;
        o.time_to_converge = o.converged ? last_outside[static_cast<size_t>(i)] : -1;
        result.converged = result.converged && o.converged;
        result.outputs.push_back(o);
      }
      for (int k : subset) {
        result.estimated.push_back(info.uncertainty[static_cast<size_t>(k)].name);
        result.estimate_final.push_back(kernel->uncertainty_estimate()[k]);
        result.estimate_true.push_back(u_true[k]);
      }
      explain_commanded_references();
    }

    /// Why a run whose references were changed by command did not converge: for each output
    /// that missed, whether the targets conflict — the weighted least-squares step from the
    /// final state toward every reference (the kernel's A S and weights, undamped unless
    /// singular) still leaves it outside tolerance — or it was still on its way.
    void explain_commanded_references() {
      if (result.converged || result.faults) return;
      const auto& info = Task::info();
      char b[160];
      std::string changed;
      for (int i = 0; i < ny; ++i) {
        const auto k = static_cast<size_t>(i);
        if (reference_commanded_at[k] < 0) continue;
        std::snprintf(b, sizeof b, "%s%s %.6g -> %.6g at t %.2f s", changed.empty() ? "" : ", ",
                      info.outputs[k].name, reference_before[i], targets[i], reference_commanded_at[k]);
        changed += b;
      }
      if (changed.empty()) return;
      TaskController<Task> c = kernel->controller();
      VectorY e = VectorY::Zero(), w = VectorY::Zero();
      for (int i = 0; i < ny; ++i) {
        const auto& o = result.outputs[static_cast<size_t>(i)];
        const int m = Task::output_measurement[static_cast<size_t>(i)];
        const bool seen = m < 0 || in.valid[static_cast<size_t>(m)];
        if (!seen || !(kernel->settings().output_weight[i] > 0)) continue;
        e[i] = o.reference - o.final;
        w[i] = kernel->settings().output_weight[i];
      }
      VectorA dq = VectorA::Zero();
      c.solve(e, w, kernel->settings().actuator_weight, dq);
      const VectorY left = e - c.A() * c.S() * dq;
      std::string conflicting, on_way, conflict_left, on_way_left;
      for (int i = 0; i < ny; ++i) {
        const auto& o = result.outputs[static_cast<size_t>(i)];
        if (o.converged) continue;
        const bool conflict = w[i] > 0 && std::abs(left[i]) > o.tolerance;
        std::string& names = conflict ? conflicting : on_way;
        std::string& rest = conflict ? conflict_left : on_way_left;
        std::snprintf(b, sizeof b, "%s%s %.3g (tolerance %.3g)", rest.empty() ? "" : ", ", o.name.c_str(),
                      std::abs(left[i]), o.tolerance);
        rest += b;
        names += (names.empty() ? "" : ", ") + o.name;
      }
      std::string note = "references changed by command: " + changed;
      if (!conflicting.empty())
        note +=
            "; " + conflicting +
            " did not converge: the targets now conflict (coupled to the commanded references, their "
            "targets were taught for the previous ones): the least-squares step from the final state toward "
            "all references still leaves " +
            conflict_left + "; command their references too, or lower their weights";
      if (!on_way.empty())
        note += "; " + on_way +
                " did not converge yet: still on their way (the least-squares step from the " +
                "final state leaves " + on_way_left + "): a longer run would converge";
      result.notes.push_back(note);
    }

    std::uint32_t last_faults = 0;

    // ----- outside the loop: telemetry out, commands in (telemetry.hpp) -------------------------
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

    /// A validated command, whole, at the cycle boundary of time t (real-time: no allocation).
    void apply(const LoopCommand& c, double t) {
      for (int k = 0; k < c.count && k < kMaxCommandChanges; ++k) {
        const LoopChange& ch = c.changes[static_cast<size_t>(k)];
        switch (ch.kind) {
          case LoopChange::reference:
            if (reference_commanded_at[static_cast<size_t>(ch.index)] < 0)
              reference_before[ch.index] = targets[ch.index];
            reference_commanded_at[static_cast<size_t>(ch.index)] = t;
            targets[ch.index] = ch.value;
            kernel->references().set_target(ch.index, ch.value);
            break;
          case LoopChange::reference_rate:
            target_rates[ch.index] = ch.value;
            kernel->references().set_limits(target_rates,
                                            VectorY::Constant(std::numeric_limits<double>::infinity()));
            break;
          case LoopChange::gain: kernel->set_gain(ch.index, ch.value); break;
          case LoopChange::weight: kernel->set_output_weight(ch.index, ch.value); break;
          case LoopChange::parameter: kernel->set_parameter(ch.index, ch.value); break;
        }
      }
      if (c.mode != 0) mode = static_cast<LoopMode>(c.mode);
    }

    LoopLayout loop_layout() const {
      const auto& info = Task::info();
      LoopLayout l;
      l.task = info.name;
      l.rate = s.rate;
      for (const auto& o : info.outputs) {
        l.outputs.emplace_back(o.name);
        l.units.emplace_back(o.unit);
        l.tolerances.push_back(o.tolerance);
      }
      for (const auto& c : info.robot) l.robot.emplace_back(c.name);
      for (const auto& c : info.feature) l.features.emplace_back(c.name);
      for (int k : subset) l.estimated.emplace_back(info.uncertainty[static_cast<size_t>(k)].name);
      for (int j = 0; j < na; ++j) l.actuators.push_back("cmd." + std::to_string(j));
      for (int i = 0; i < ny; ++i) {
        l.targets.push_back(targets[i]);
        l.target_rates.push_back(target_rates[i]);
        l.gains.push_back(kernel->settings().gain[i]);
        l.weights.push_back(kernel->settings().output_weight[i]);
      }
      for (const auto& p : info.parameters)
        if (p.tunable) {
          l.parameters.emplace_back(p.name);
          l.parameter_index.push_back(p.index);
          l.parameter_values.push_back(kernel->parameters()[p.index]);
          l.parameter_min.push_back(p.min);
          l.parameter_max.push_back(p.max);
          l.parameter_default.push_back(p.value);
        }
      model_check =
          std::make_shared<ParameterModelCheck<Task>>(kernel->settings(), subset, l.parameter_index);
      if (started) model_check->set_start(q, kernel->feature_estimate(), kernel->uncertainty_estimate());
      l.model_check = model_check;
      return l;
    }
  };

  // ----- the periodic runner's App -----------------------------------------------------------
  struct Row {
    std::uint64_t period = 0;
    std::array<double, kMaxColumns> values{};
    VectorF f_hat = VectorF::Zero();  // telemetry only
    LoopMode mode = LoopMode::run;
  };

  class Cycle {
   public:
    using State = Row;
    explicit Cycle(World& w)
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
    /// From the watchdog thread too: the hardware's lock-free stop request, honoured by
    /// this thread's next read() or write() (zero / quick stop until recover()).
    void command_zero() noexcept { w_.hw->request_stop(); }
    void snapshot(const realtime::CycleTiming& t, Row& r) const {
      r.period = t.period;
      w_.row(time(t), r.values);
      if (w_.s.telemetry) {
        r.f_hat = w_.kernel->feature_estimate();
        r.mode = w_.mode;
      }
    }

   private:
    double time(const realtime::CycleTiming& t) const { return static_cast<double>(t.period) * w_.dt; }
    /// A bus gets the schedule's CLOCK_MONOTONIC time; a simulation the period's time.
    std::int64_t hw_time(const realtime::CycleTiming& t) const {
      return w_.monotonic ? t.scheduled_ns : w_.sim_time_ns(time(t));
    }
    World& w_;
    realtime::SpscRing<LoopCommand>* commands_;
    realtime::SpscRing<LoopCommandApplied>* applied_;
  };

  /// The logging thread: drains the ring, keeps the first record of every decimation slot
  /// and the last one, until the runner has finished and the ring is empty.
  template <class Runner>
  static void consume(Runner& runner, World& w, const std::atomic<bool>& producer_done) {
    auto& ring = runner.ring();
    const auto width = static_cast<std::size_t>(w.columns);
    std::uint64_t last_slot = 0, last_logged = 0;
    bool any = false;
    Row last;
    LoopState state;
    const auto log = [&](const Row& r) {
      w.result.data.insert(w.result.data.end(), r.values.begin(),
                           r.values.begin() + static_cast<long>(width));
      ++w.result.realtime.rows_from_ring;
      last_logged = r.period;
    };
    for (;;) {
      const bool done = producer_done.load(std::memory_order_acquire);
      while (const auto* rec = ring.front()) {
        const Row& r = rec->state;
        const std::uint64_t slot = r.period / static_cast<std::uint64_t>(w.decimation);
        if (!any || slot > last_slot) log(r);
        if (w.progress_due(r.values[0]))
          w.progress(r.values, static_cast<long long>(runner.overruns()), false);
        if (LoopTelemetry* tel = w.s.telemetry) publish(*tel, runner, w, rec->timing, r, state);
        last_slot = slot;
        any = true;
        last = r;
        ring.release();
      }
      if (done) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (any && last.period != last_logged) log(last);
    if (any) w.progress(last.values, static_cast<long long>(runner.overruns()), true);
  }

  /// One record to the telemetry (the logging thread). Mode stop ends the run.
  template <class Runner>
  static void publish(LoopTelemetry& tel, Runner& runner, const World& w, const realtime::CycleTiming& t,
                      const Row& r, LoopState& s) {
    s.timing = t;
    s.mode = r.mode;
    s.nq = nq, s.na = na, s.ny = ny, s.nf = Task::nf, s.ne = static_cast<int>(w.subset.size());
    int c = 0;
    s.t = r.values[c++];
    for (int i = 0; i < ny; ++i) {
      s.y[i] = r.values[c++];
      s.y_d[i] = r.values[c++];
      s.valid[i] = r.values[c++] != 0;
    }
    for (int i = 0; i < nq; ++i) s.q[i] = r.values[c++];
    for (int j = 0; j < na; ++j) s.command[j] = r.values[c++];
    for (int k = 0; k < s.ne; ++k) s.u_hat[k] = r.values[c++];
    s.kernel_faults = static_cast<std::uint32_t>(r.values[c++]);
    for (int i = 0; i < Task::nf; ++i) s.f_hat[i] = r.f_hat[i];
    s.overruns = runner.overruns();
    s.missed_periods = runner.missed_periods();
    s.ring_dropped = runner.ring().dropped();
    tel.state(s);
    if (r.mode == LoopMode::stop) runner.request_stop();
  }
  static_assert(kMaxColumns > 0 && nq <= kMaxTelemetrySize && na <= kMaxTelemetrySize &&
                    ny <= kMaxTelemetrySize && Task::nf <= kMaxTelemetrySize && nu <= kMaxTelemetrySize,
                "the task is too large for LoopState (kMaxTelemetrySize)");

  template <class H>
  static void bins(const H& h, std::vector<std::array<std::int64_t, 3>>& out) {
    out.clear();
    for (int i = 0; i < H::kBins; ++i)
      if (const auto n = h.bin_count(i))
        out.push_back({H::bin_lower(i), H::bin_upper(i), static_cast<std::int64_t>(n)});
  }

  static int output_index(const std::string& name) {
    const auto& o = Task::info().outputs;
    for (size_t i = 0; i < o.size(); ++i)
      if (name == o[i].name) return static_cast<int>(i);
    throw std::invalid_argument("run: no output named '" + name + "'");
  }

  static std::vector<int> estimated_subset(const RunSettings& s) {
    const auto& info = Task::info();
    std::vector<int> subset;
    for (const auto& e : s.estimate) {
      if (e == "none") continue;
      std::string name =
          e == "default" ? std::string(info.uncertainty_groups.empty() ? "" : info.uncertainty_groups[0].name)
                         : e;
      if (name.empty()) continue;
      bool found = false;
      for (const auto& g : info.uncertainty_groups)
        if (name == g.name) {
          for (int j = 0; j < g.size; ++j) subset.push_back(g.offset + j);
          found = true;
        }
      for (size_t j = 0; j < info.uncertainty.size() && !found; ++j)
        if (name == info.uncertainty[j].name) {
          subset.push_back(static_cast<int>(j));
          found = true;
        }
      if (!found)
        throw std::invalid_argument("run: --estimate names '" + name +
                                    "', which is no uncertainty group or coordinate");
    }
    return subset;
  }

  static VectorQ read_q(const hal::RobotHardware& hw, const std::vector<int>& free) {
    VectorQ q = VectorQ::Zero();
    for (size_t k = 0; k < free.size(); ++k) q[free[k]] = hw.drive(static_cast<int>(k)).position;
    if constexpr (Task::has_differential_drive) {
      const auto c = hw.cart_pose();
      const auto r = cart_coordinates_from_world_pose(c.x, c.y, c.heading);
      q[Task::drive_x] = r[0];
      q[Task::drive_y] = r[1];
      q[Task::drive_psi] = r[2];
    }
    return q;
  }

  static void column_names(RunResult& r, const std::vector<int>& subset) {
    const auto& info = Task::info();
    r.columns.push_back("t");
    for (const auto& o : info.outputs) {
      r.columns.push_back(o.name);
      r.columns.push_back(std::string(o.name) + ".ref");
      r.columns.push_back(std::string(o.name) + ".valid");
    }
    for (const auto& c : info.robot) r.columns.push_back(std::string("q.") + c.name);
    for (int j = 0; j < na; ++j) r.columns.push_back("cmd." + std::to_string(j));
    for (int k : subset)
      r.columns.push_back(std::string("uhat.") + info.uncertainty[static_cast<size_t>(k)].name);
    r.columns.push_back("faults");
  }

  RunSettings s_;
  OpenHardware open_ = nullptr;
  std::array<double, kMaxColumns> row_{};
};

}  // namespace tasc::loop
