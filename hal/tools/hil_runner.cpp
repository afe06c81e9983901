#include "hil_runner.hpp"

#include <tasc/hal/canopen/frame_recorder.hpp>
#include <tasc/hal/canopen/master.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

namespace tasc::hal::hil {

using namespace canopen;

namespace {

class Runner {
 public:
  Runner(const HalConfig& c, CanBus& bus, Clock& clock, Injector& inj, const HilOptions& o, std::ostream& out)
      : c_(c),
        recorder_(static_cast<std::size_t>((o.seconds / c.canopen.sync_period_s + 20000) *
                                           (3.0 * static_cast<double>(c.drives.size()) + 4))),
        rbus_(bus, recorder_),
        master_(c, rbus_),
        clock_(clock),
        inj_(inj),
        o_(o),
        out_(out),
        period_(static_cast<std::int64_t>(c.canopen.sync_period_s * 1e9)),
        velocity_(c.drives.size(), 0.0),
        integrated_(c.drives.size(), 0.0) {}

  void report(const CheckResult& r) {
    out_ << (r.ok ? "PASS " : "FAIL ") << r.name << ": " << r.detail << std::endl;
    failures_ += r.ok ? 0 : 1;
  }

  // One control cycle at the next period boundary.
  void cycle(bool motion) {
    next_ += period_;
    if (clock_.now_ns() > next_ + period_) {  // overran: skip the missed cycles, no burst of SYNCs
      ++overruns_;
      next_ = clock_.now_ns();
    }
    clock_.sleep_until_ns(next_);
    const std::int64_t now = clock_.now_ns();
    rbus_.set_time(now);
    master_.read(now);
    const double t = static_cast<double>(now - t0_) * 1e-9;
    for (std::size_t i = 0; i < velocity_.size(); ++i) {
      const double v =
          motion ? 0.3 * c_.drives[i].max_velocity * std::sin(2 * M_PI * 0.5 * t + static_cast<double>(i))
                 : 0.0;
      velocity_[i] = master_.phase() == MasterPhase::operational ? v : 0.0;
    }
    master_.write(now, velocity_);
    last_now_ = now;
  }

  bool cycle_until(bool motion, std::int64_t timeout_ns, auto done) {
    const std::int64_t end = clock_.now_ns() + timeout_ns;
    while (!done()) {
      if (clock_.now_ns() > end) return false;
      cycle(motion);
    }
    return true;
  }

  int run() {
    t0_ = clock_.now_ns();
    rbus_.set_time(t0_);
    // ----- bring-up -----
    master_.configure(t0_);
    const std::int64_t sdo_end = t0_ + 5'000'000'000;
    while (master_.phase() == MasterPhase::configuring && clock_.now_ns() < sdo_end) {
      clock_.sleep_ns(100'000);
      rbus_.set_time(clock_.now_ns());
      master_.read(clock_.now_ns());
    }
    const auto steps = master_.sdo_plan(0).size();
    report({"sdo configuration", master_.phase() == MasterPhase::configured,
            master_.phase() == MasterPhase::configured
                ? std::to_string(steps) + " expedited writes to each of " + std::to_string(c_.drives.size()) +
                      " drives"
                : std::string("phase ") + to_string(master_.phase()) + ": " + master_.fault().describe()});
    if (master_.phase() != MasterPhase::configured) return failures_;

    next_ = clock_.now_ns();
    rbus_.set_time(next_);
    master_.start(next_);
    const std::int64_t t_start = next_;
    const bool up = cycle_until(false, static_cast<std::int64_t>(c_.canopen.enable_timeout_ms) * 2'000'000,
                                [&] { return master_.phase() != MasterPhase::enabling; });
    report({"all drives operation enabled", up && master_.phase() == MasterPhase::operational,
            master_.phase() == MasterPhase::operational
                ? fmt_ms("after %.1f ms", clock_.now_ns() - t_start)
                : std::string("phase ") + to_string(master_.phase()) + ": " + master_.fault().describe()});
    if (master_.phase() != MasterPhase::operational) return failures_;

    // ----- cyclic motion; positions cross the bus -----
    std::vector<double> start(c_.drives.size());
    for (std::size_t i = 0; i < start.size(); ++i) start[i] = master_.drive(static_cast<int>(i)).position;
    const auto cycles = static_cast<long>(o_.seconds / c_.canopen.sync_period_s);
    double moved = 0, worst = 0;
    // The drives integrate each command from the SYNC that applies it to the next one, over
    // the real interval between them (longer after a skipped cycle): integrate the same way.
    std::vector<double> commanded(c_.drives.size(), 0.0), held(c_.drives.size(), 0.0);
    std::int64_t last_sync = -1;
    const auto integrate = [&] {
      for (std::size_t i = 0; i < commanded.size(); ++i) {
        if (last_sync >= 0) commanded[i] += held[i] * static_cast<double>(last_now_ - last_sync) * 1e-9;
        held[i] = velocity_[i];
        moved = std::max(moved, std::abs(master_.drive(static_cast<int>(i)).position - start[i]));
      }
      last_sync = last_now_;
    };
    for (long k = 0; k < cycles && master_.phase() == MasterPhase::operational; ++k) {
      cycle(true);
      integrate();
    }
    for (int k = 0; k < 3; ++k) {  // the last commands take effect and come back
      cycle(false);
      integrate();
    }
    // The drives see each SYNC a little after it was sent, so measured and commanded differ
    // by about (velocity change) x (delivery delay): judged in seconds of full-speed travel of
    // each drive, at most 20 ms (a wrong unit or gear ratio is off by the whole travel).
    double worst_s = 0;
    for (std::size_t i = 0; i < start.size(); ++i) {
      const double d = master_.drive(static_cast<int>(i)).position - start[i];
      worst = std::max(worst, std::abs(d - commanded[i]));
      worst_s = std::max(worst_s, std::abs(d - commanded[i]) / c_.drives[i].max_velocity);
    }
    char b[240];
    std::snprintf(
        b, sizeof b,
        "%ld cycles, largest travel %.4f rad, worst |measured - commanded| %.2e rad = %.1f ms at full "
        "speed (allowed 20 ms)",
        cycles, moved, worst, worst_s * 1e3);
    report({"cyclic motion over the bus",
            master_.phase() == MasterPhase::operational && moved > 1e-3 && worst_s < 0.02,
            master_.phase() == MasterPhase::operational ? b : master_.fault().describe()});
    report({"recorder capacity", recorder_.dropped() == 0,
            std::to_string(recorder_.frames().size()) + " frames recorded"});
    report(check_nmt_start_before_pdo(recorder_.frames(), c_));
    report(check_sync_period(recorder_.frames(), c_, o_.sync_tolerance, o_.sync_outliers));
    for (const auto& r : check_enable_sequences(recorder_.frames(), c_)) report(r);

    if (o_.faults) scenarios();
    out_ << "info: " << overruns_ << " control cycle overrun(s) (missed cycles skipped)" << std::endl;
    return failures_;
  }

  static std::string fmt_ms(const char* f, std::int64_t ns) {
    char b[80];
    std::snprintf(b, sizeof b, f, static_cast<double>(ns) * 1e-6);
    return b;
  }

  void scenario(const std::string& name, const std::string& command, FaultKind kind, int node,
                std::uint32_t code, std::int64_t deadline_ns) {
    deadline_ns += static_cast<std::int64_t>(o_.slack_ms * 1e6);
    if (master_.phase() != MasterPhase::operational) {  // an earlier failure: recover, go on
      report({name, false,
              std::string("not operational before the injection (") + master_.fault().describe() + ")"});
      master_.reset(clock_.now_ns());
      cycle_until(false, static_cast<std::int64_t>(c_.canopen.enable_timeout_ms) * 2'000'000,
                  [&] { return master_.phase() != MasterPhase::enabling; });
      if (master_.phase() != MasterPhase::operational) return;
      for (int k = 0; k < 20; ++k) cycle(true);
    }
    const std::int64_t t_inject = clock_.now_ns();
    const std::string err = inj_.inject(command, t_inject);
    if (!err.empty()) {
      report({name, false, "injection '" + command + "' failed: " + err});
      return;
    }
    cycle_until(true, 3 * deadline_ns + 500'000'000, [&] { return master_.fault_latched(); });
    const Fault f = master_.fault();
    const bool right =
        master_.fault_latched() && f.kind == kind && f.node == node && (code == 0 || f.code == code);
    report({name + ": fault reported", right,
            master_.fault_latched() ? f.describe() : std::string("no fault detected")});
    for (int k = 0; k < 25; ++k) cycle(true);  // the controller keeps asking to move; nothing must move
    const std::string clear = inj_.inject("clear", clock_.now_ns());
    for (int k = 0; k < 5; ++k) cycle(true);
    report({name + ": no re-enable without reset", master_.phase() == MasterPhase::fault,
            std::string("phase ") + to_string(master_.phase()) + " after the cause was cleared"});
    const std::int64_t t_reset = clock_.now_ns();
    master_.reset(t_reset);
    // A heartbeat loss is due consumer time after the last heartbeat, which may have been
    // sent after the injection was requested (the drive acts on it when it reads it).
    std::int64_t t_ref = t_inject;
    if (kind == FaultKind::heartbeat_lost)
      for (const auto& x : recorder_.frames())
        if (!x.from_master && x.t_ns <= f.detected_ns && x.t_ns > t_ref)
          if (const auto h = decode_heartbeat(x.frame); h && h->node == node) t_ref = x.t_ns;
    report(check_fault_reaction(recorder_.frames(), c_, name + ": reaction", t_ref, deadline_ns, t_reset));
    const bool back = cycle_until(false, static_cast<std::int64_t>(c_.canopen.enable_timeout_ms) * 2'000'000,
                                  [&] { return master_.phase() != MasterPhase::enabling; });
    report({name + ": enabled again after reset",
            back && master_.phase() == MasterPhase::operational && clear.empty(),
            master_.phase() == MasterPhase::operational
                ? fmt_ms("after %.1f ms", clock_.now_ns() - t_reset)
                : std::string("phase ") + to_string(master_.phase()) + ": " + master_.fault().describe() +
                      " " + clear});
    for (int k = 0; k < 20; ++k) cycle(true);
  }

  void scenarios() {
    const auto& b = c_.canopen;
    const std::size_t n = c_.drives.size();
    const int a = c_.drives[0].node_id, m = c_.drives[n / 2].node_id, z = c_.drives[n - 1].node_id;
    scenario("heartbeat loss node " + std::to_string(a), "heartbeat-stop " + std::to_string(a),
             FaultKind::heartbeat_lost, a, 0,
             static_cast<std::int64_t>(b.heartbeat_consumer_ms) * 1'000'000 + 2 * period_);
    scenario("drive fault node " + std::to_string(m), "fault " + std::to_string(m) + " 0x2310",
             FaultKind::emergency, m, 0x2310, 2 * period_);
    scenario("bus off", "bus-off", FaultKind::bus_off, 0, 0, 2 * period_);
    scenario("tpdo drop node " + std::to_string(z), "tpdo-drop " + std::to_string(z), FaultKind::tpdo_missing,
             z, 0, (b.max_missed_tpdo + 2) * period_);
    const double delay_ms = static_cast<double>((b.max_missed_tpdo + 3) * period_) * 1e-6;
    char cmd[80];
    std::snprintf(cmd, sizeof cmd, "tpdo-delay %d %.3f", m, delay_ms);
    scenario("tpdo delay node " + std::to_string(m), cmd, FaultKind::tpdo_missing, m, 0,
             (b.max_missed_tpdo + 2) * period_);
  }

 private:
  const HalConfig& c_;
  FrameRecorder recorder_;
  RecordingBus rbus_;
  CanopenMaster master_;
  Clock& clock_;
  Injector& inj_;
  HilOptions o_;
  std::ostream& out_;
  std::int64_t period_, next_ = 0, t0_ = 0, last_now_ = 0;
  std::vector<double> velocity_, integrated_;
  int failures_ = 0;
  long overruns_ = 0;
};

}  // namespace

int run_hil(const HalConfig& config, CanBus& bus, Clock& clock, Injector& injector, const HilOptions& options,
            std::ostream& out) {
  Runner r(config, bus, clock, injector, options, out);
  return r.run();
}

}  // namespace tasc::hal::hil
