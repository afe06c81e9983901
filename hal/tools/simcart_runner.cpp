#include "simcart_runner.hpp"

#include "control_socket.hpp"

#include <tasc/hal/canopen/cia402.hpp>
#include <tasc/hal/canopen/frame_recorder.hpp>
#include <tasc/hal/canopen/protocol.hpp>
#include <tasc/hal/canopen_backend.hpp>
#include <tasc/hal/socketcan_bus.hpp>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>

namespace tasc::hal::tools {
namespace {
volatile std::sig_atomic_t stop_requested = 0;
void on_signal(int) {
  stop_requested = 1;
}

// The drives' side of the bus, recorded (frames from the master: received; the drives':
// sent), and the master's phases seen from the frames: the start move begins with the
// first non-zero target velocity, the loop with the first non-zero target after a SYNC
// period in which every target was zero (the end of the move).
class Tap : public canopen::CanBus {
 public:
  Tap(canopen::CanBus& inner, const HalConfig& c, canopen::FrameRecorder* rec)
      : inner_(inner), c_(c), rec_(rec) {}
  std::int64_t now = 0, move_ns = -1, loop_ns = -1;
  bool send(const canopen::CanFrame& f) override {
    if (rec_) rec_->record(now, f, false);
    return inner_.send(f);
  }
  bool receive(canopen::CanFrame& f) override {
    if (!inner_.receive(f)) return false;
    if (rec_) rec_->record(now, f, true);
    observe(f);
    return true;
  }

 private:
  void observe(const canopen::CanFrame& f) {
    if (f.error) return;
    if (canopen::is_sync(f, c_.canopen.sync_cob_id)) {
      if (move_ns >= 0 && loop_ns < 0 && rpdos_ > 0) {
        if (!nonzero_) zero_cycle_ = true;
      }
      nonzero_ = false, rpdos_ = 0;
      return;
    }
    if (const int i = reader_.drive_of_rpdo(f); i >= 0)
      if (const auto p = reader_.rpdo(i, f)) {
        ++rpdos_;
        if (p->target_velocity == 0) return;
        nonzero_ = true;
        if (move_ns < 0) move_ns = now;
        if (zero_cycle_ && loop_ns < 0) loop_ns = now;
      }
  }
  canopen::CanBus& inner_;
  const HalConfig& c_;
  canopen::DrivePdoReader reader_{c_};
  canopen::FrameRecorder* rec_;
  bool nonzero_ = false, zero_cycle_ = false;
  int rpdos_ = 0;
};

// `mark NAME` (--inject or the control socket): a reference time for the stop checks, with no
// effect on the drives (e.g. right before the test sends the master SIGTERM).
bool is_mark(const std::string& command) {
  return command.rfind("mark ", 0) == 0 && command.size() > 5;
}

// After a mark: the master ramped every drive's target velocity to zero before its quick stop:
// per drive, from its largest |target| after the mark on, |target| never grows, the last
// target before the drive's first quick stop is 0, and every drive was at zero no sooner than
// min_ramp_ns after the mark (a ramp, not a step to zero).
canopen::CheckResult check_ramp_to_zero(const std::vector<canopen::RecordedFrame>& r, const HalConfig& c,
                                        const std::string& name, std::int64_t t_mark,
                                        std::int64_t min_ramp_ns) {
  const std::size_t n = c.drives.size();
  std::vector<std::int64_t> peak(n, 0), last(n, 0), t_zero(n, -1);
  std::vector<bool> stopped(n, false);
  std::vector<std::string> grew(n);
  int nonzero = 0;
  canopen::DrivePdoReader reader(c);
  for (const auto& x : r) {
    if (!x.from_master || x.t_ns < t_mark) continue;
    for (std::size_t i = 0; i < n; ++i) {
      if (stopped[i] || reader.drive_of_rpdo(x.frame) != static_cast<int>(i)) continue;
      const auto p = reader.rpdo(static_cast<int>(i), x.frame);
      if (!p) continue;
      if (p->controlword == canopen::kCwQuickStop) {
        stopped[i] = true;
        continue;
      }
      const std::int64_t v = std::abs(static_cast<std::int64_t>(p->target_velocity));
      if (v > peak[i])
        peak[i] = v, grew[i].clear();  // before the signal the loop still ran
      else if (v > last[i] && grew[i].empty())
        grew[i] = std::to_string(last[i]) + " -> " + std::to_string(v);
      if (v != 0)
        ++nonzero, t_zero[i] = -1;
      else if (t_zero[i] < 0)
        t_zero[i] = x.t_ns;
      last[i] = v;
    }
  }
  canopen::CheckResult res{name, true, ""};
  std::int64_t all_zero = t_mark;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string node = "node " + std::to_string(c.drives[i].node_id);
    if (!stopped[i]) res.ok = false, res.detail += node + ": no quick stop after the mark; ";
    if (!grew[i].empty())
      res.ok = false, res.detail += node + ": |target| grew in the ramp (" + grew[i] + "); ";
    if (last[i] != 0)
      res.ok = false,
      res.detail += node + ": last target before quick stop " + std::to_string(last[i]) + "; ";
    if (t_zero[i] > all_zero) all_zero = t_zero[i];
  }
  const double ms = static_cast<double>(all_zero - t_mark) * 1e-6;
  if (nonzero == 0) res.ok = false, res.detail += "no non-zero target after the mark: nothing ramped; ";
  if (all_zero - t_mark < min_ramp_ns) res.ok = false, res.detail += "at zero too soon for a ramp; ";
  char b[160];
  std::snprintf(b, sizeof b,
                "every drive's target at zero %.1f ms after the mark (at least %.1f ms), %d non-zero "
                "targets on the way, then quick stop",
                ms, static_cast<double>(min_ramp_ns) * 1e-6, nonzero);
  res.detail += b;
  return res;
}

// The node id of a command ("heartbeat-stop 20", "fault 3 0x2310"), or -1.
int node_of(const std::string& command) {
  std::istringstream in(command);
  std::string verb;
  int node = -1;
  in >> verb >> node;
  return in ? node : -1;
}
}  // namespace

void add_simcart_options(CLI::App& app, SimcartOptions& o, const std::string& extra_commands) {
  app.add_option("--config", o.config_path, "hardware configuration (YAML)")->required();
  app.add_option("--interface", o.interface,
                 "CAN interface (default: canopen.interface of the configuration)");
  app.add_option("--control", o.control, "fault-injection control socket (unix datagram)")
      ->capture_default_str();
  app.add_flag("--no-control", o.no_control, "no control socket");
  app.add_option(
      "--inject", o.injections,
      "COMMAND@SECONDS after start, COMMAND@move+SECONDS or COMMAND@loop+SECONDS, e.g. "
      "'heartbeat-stop 3@5' (drives: heartbeat-stop N, fault N CODE, tpdo-drop N [COUNT], "
      "tpdo-delay N MS, bus-off, clear [N]; sensor nodes: heartbeat-stop N, fault N CODE, freeze N, "
      "tpdo-drop N, value N NAME VALUE, clear [N]; mark NAME: a reference time for the stop checks" +
          (extra_commands.empty() ? std::string() : "; " + extra_commands) + ")");
  app.add_option("--duration", o.duration, "exit after this many seconds (0 = until SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1e7));
  app.add_flag("--record", o.record,
               "record the bus; at exit check the master's heartbeat, SYNC gaps, stop sequences");
  app.add_option("--heartbeat-tolerance", o.heartbeat_tolerance,
                 "--record: the master heartbeat's median interval within this fraction of its period")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option(
         "--max-sync-gap-ms", o.max_sync_gap_ms,
         "--record: the largest SYNC gap allowed from 2 s before the loop's first command to 0.2 s after")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--stop-deadline-ms", o.stop_deadline_ms,
                 "--record: check the stop sequence after each injected fault (a drive's, or a sensor node's "
                 "whose loss is a fault); quick stop to every drive within this after an EMCY (after the "
                 "heartbeat consumer time + this for heartbeat-stop)")
      ->check(CLI::Range(-1.0, 1e6));
  app.add_option("--stop-ramp-ms", o.stop_ramp_ms,
                 "--record: after each 'mark NAME', also check that the targets ramped to zero before the "
                 "quick stop, taking at least this")
      ->check(CLI::Range(0.0, 1e6));
}

int run_simcart(const SimcartOptions& o, SimcartWorld* world) {
  std::string interface = o.interface, control = o.no_control ? std::string() : o.control;
  const bool record = o.record;
  const double heartbeat_tolerance = o.heartbeat_tolerance, max_sync_gap_ms = o.max_sync_gap_ms,
               stop_deadline_ms = o.stop_deadline_ms, stop_ramp_ms = o.stop_ramp_ms;
  const std::vector<std::string>& injections = o.injections;
  const double duration = o.duration;

  try {
    const HalConfig config = load_hal_config(o.config_path);
    if (interface.empty()) interface = config.canopen.interface;
    SocketCanBus socket(interface);
    canopen::FrameRecorder recorder(record ? std::size_t{1} << 19 : 0);
    Tap bus(socket, config, record ? &recorder : nullptr);
    canopen::SimulatedDriveSet drives(config, bus);
    enum class From { start, move, loop };
    struct Pending {
      std::string command;
      std::int64_t at_ns;
      From from;
    };
    struct Injected {
      std::string command;
      std::int64_t t_ns;
    };
    std::vector<Pending> pending;
    std::vector<Injected> injected;
    for (const auto& s : injections) {
      const auto at = s.rfind('@');
      if (at == std::string::npos)
        throw std::invalid_argument(
            "--inject '" + s + "': expected COMMAND@SECONDS, COMMAND@move+SECONDS or COMMAND@loop+SECONDS");
      std::string when = s.substr(at + 1);
      From from = From::start;
      for (const auto& [prefix, f] : {std::pair{"move+", From::move}, std::pair{"loop+", From::loop}})
        if (when.rfind(prefix, 0) == 0) from = f, when = when.substr(5);
      double seconds = 0;
      try {
        std::size_t used = 0;
        seconds = std::stod(when, &used);
        if (used != when.size() || !(seconds >= 0)) throw std::invalid_argument("");
      } catch (const std::exception&) {
        throw std::invalid_argument("--inject '" + s + "': '" + s.substr(at + 1) +
                                    "' is not SECONDS, move+SECONDS or loop+SECONDS (SECONDS >= 0)");
      }
      pending.push_back({s.substr(0, at), static_cast<std::int64_t>(seconds * 1e9), from});
    }
    const int control_fd = control.empty() ? -1 : tools::bind_datagram_socket(control);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    MonotonicClock clock;
    const std::int64_t t0 = clock.now_ns();
    bus.now = t0;
    // One command: the world's own, else the drives' and sensor nodes'.
    const auto run_command = [&](const std::string& line, std::int64_t now) -> std::string {
      if (is_mark(line)) return "";
      if (world)
        if (auto r = world->command(line, now)) return *r;
      return drives.command(line, now);
    };
    if (world) world->attach(drives, t0);
    drives.power_on(t0);
    std::cout << "tasc-simcart: " << drives.size() << " drives (nodes";
    for (int i = 0; i < drives.size(); ++i) std::cout << ' ' << drives.drive(i).node();
    if (drives.sensor_count() > 0) std::cout << "), " << drives.sensor_count() << " sensor nodes (";
    for (int k = 0; k < drives.sensor_count(); ++k)
      std::cout << (k ? " " : "") << drives.sensor(k).name() << '=' << drives.sensor(k).node();
    std::cout << ") on " << interface << (control_fd >= 0 ? ", control socket " + control : std::string())
              << std::endl;
    std::cout << "tasc-simcart: "
              << (world ? world->describe()
                        : std::string("no world: the sensor nodes send what 'value' sets (0); `tasc simcart` "
                                      "computes them from the true world"))
              << std::endl;
    while (!stop_requested) {
      const std::int64_t now = clock.now_ns();
      if (duration > 0 && now - t0 > static_cast<std::int64_t>(duration * 1e9)) break;
      pollfd p[2] = {{socket.fd(), POLLIN, 0}, {control_fd, POLLIN, 0}};
      ::poll(p, control_fd >= 0 ? 2 : 1, 1);
      bus.now = clock.now_ns();
      drives.process(bus.now);
      if (world) world->tick(bus.now);
      for (auto it = pending.begin(); it != pending.end();) {
        const std::int64_t base = it->from == From::start  ? t0
                                  : it->from == From::move ? bus.move_ns
                                                           : bus.loop_ns;
        if (base >= 0 && clock.now_ns() - base >= it->at_ns) {
          bus.now = clock.now_ns();
          const std::string err = run_command(it->command, bus.now);
          char mono[64];
          std::snprintf(mono, sizeof mono, " (CLOCK_MONOTONIC %.6f s)", static_cast<double>(bus.now) * 1e-9);
          std::cout << "tasc-simcart: inject '" << it->command << "' at " << (bus.now - t0) * 1e-9 << " s"
                    << mono << ": " << (err.empty() ? "ok" : err) << std::endl;
          if (err.empty()) injected.push_back({it->command, bus.now});
          it = pending.erase(it);
        } else {
          ++it;
        }
      }
      if (control_fd >= 0 && (p[1].revents & POLLIN)) {
        char buf[512];
        sockaddr_un from{};
        socklen_t len = sizeof from;
        const ssize_t n =
            ::recvfrom(control_fd, buf, sizeof buf - 1, 0, reinterpret_cast<sockaddr*>(&from), &len);
        if (n > 0) {
          buf[n] = 0;
          const std::string err = run_command(buf, clock.now_ns());
          if (err.empty() && is_mark(buf)) injected.push_back({buf, clock.now_ns()});
          std::cout << "tasc-simcart: control '" << buf << "': " << (err.empty() ? "ok" : err) << std::endl;
          const std::string answer = err.empty() ? "ok" : "error: " + err;
          if (len > sizeof(sa_family_t))
            ::sendto(control_fd, answer.data(), answer.size(), 0, reinterpret_cast<sockaddr*>(&from), len);
        }
      }
    }
    if (control_fd >= 0) {
      ::close(control_fd);
      ::unlink(control.c_str());
    }
    // What the drives did, for a HIL check that positions crossed the bus.
    for (int i = 0; i < drives.size(); ++i) {
      char line[160];
      std::snprintf(line, sizeof line, "tasc-simcart: final node %d position %.9f rad (%.6f counts/rad)",
                    drives.drive(i).node(), drives.drive(i).position_rad(),
                    config.drives[static_cast<std::size_t>(i)].counts_per_rad());
      std::cout << line << '\n';
    }
    if (world) world->report(std::cout);
    std::cout << "tasc-simcart: stopped" << std::endl;
    if (!record) return 0;
    // What the master did, from the recorded bus.
    int failed = 0;
    const auto report = [&](const canopen::CheckResult& r) {
      std::cout << (r.ok ? "PASS " : "FAIL ") << r.name << ": " << r.detail << std::endl;
      failed += r.ok ? 0 : 1;
    };
    const auto& frames = recorder.frames();
    std::cout << "tasc-simcart: " << frames.size() << " frames recorded (" << recorder.dropped()
              << " dropped)"
              << (bus.move_ns >= 0 ? ", start move at " + std::to_string((bus.move_ns - t0) * 1e-9) + " s"
                                   : "")
              << (bus.loop_ns >= 0 ? ", loop at " + std::to_string((bus.loop_ns - t0) * 1e-9) + " s" : "")
              << std::endl;
    if (config.canopen.master_heartbeat_ms > 0)
      report(canopen::check_master_heartbeat_period(frames, config, heartbeat_tolerance));
    const canopen::CheckResult gap = canopen::check_max_sync_gap(frames, config, 0);
    std::cout << "INFO " << gap.name << ": " << gap.detail << std::endl;
    // The handover to the real-time loop: the 2 s before its first command and 0.2 s after.
    if (max_sync_gap_ms > 0 && bus.loop_ns < 0) {
      std::cout << "FAIL SYNC gap at the handover: the loop never started" << std::endl;
      ++failed;
    } else if (max_sync_gap_ms > 0) {
      report(canopen::check_max_sync_gap(frames, config, static_cast<std::int64_t>(max_sync_gap_ms * 1e6),
                                         bus.loop_ns - 2'000'000'000, bus.loop_ns + 200'000'000,
                                         "SYNC gap at the handover to the loop"));
    }
    if (stop_deadline_ms >= 0)
      for (const auto& i : injected) {
        const bool heartbeat = i.command.rfind("heartbeat-stop", 0) == 0, mark = is_mark(i.command);
        if (!mark && i.command.rfind("fault", 0) != 0 && !heartbeat) continue;
        if (mark && stop_ramp_ms > 0)
          report(check_ramp_to_zero(frames, config, "ramp to zero after '" + i.command + "'", i.t_ns,
                                    static_cast<std::int64_t>(stop_ramp_ms * 1e6)));
        // A sensor node's fault or heartbeat loss stops the drives only where its loss is a
        // fault; its own heartbeat consumer time then.
        double consumer_ms = config.canopen.heartbeat_consumer_ms;
        if (const canopen::SimulatedSensorNode* n = drives.sensor_by_node(node_of(i.command))) {
          const SensorConfig* sc = config.sensor(n->name());
          if (!sc || sc->on_loss != SensorReaction::fault) continue;
          consumer_ms = sc->heartbeat_consumer_ms;
        }
        const double deadline_ms = stop_deadline_ms + (heartbeat ? consumer_ms : 0);
        report(canopen::check_stop_sequence(frames, config, "stop sequence after '" + i.command + "'", i.t_ns,
                                            static_cast<std::int64_t>(deadline_ms * 1e6)));
      }
    if (stop_deadline_ms >= 0 && injected.empty()) {
      std::cout << "FAIL stop sequence: nothing was injected" << std::endl;
      ++failed;
    }
    std::cout << (failed ? "FAIL" : "PASS") << " tasc-simcart checks: " << failed << " failed" << std::endl;
    return failed ? 3 : 0;
  } catch (const std::exception& e) {
    std::cerr << "tasc-simcart: " << e.what() << std::endl;
    return 2;
  }
}

}  // namespace tasc::hal::tools
