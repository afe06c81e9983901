#include <tasc/json.hpp>
#include <tasc/loop/simulation.hpp>
#include <tasc/loop/version.hpp>
#include <tasc/task.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

namespace tasc::loop {

namespace {
std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

bool SettingRange::contains(double v) const {
  return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
}

std::string SettingRange::text() const {
  return (lo_open ? "(" : "[") + g(lo) + ", " + g(hi) + "]" + (*unit ? std::string(" ") + unit : "");
}

std::string SettingRange::check(double v) const {
  if (contains(v)) return "";
  return "must be a finite number in " + text() + ", got " + g(v);
}

void validate(const RunSettings& s, SettingNames names) {
  const bool cli = names == SettingNames::options;
  const auto fail = [](const std::string& what) { throw std::invalid_argument("run: " + what); };
  const auto in = [&](const SettingRange& r, double v, const char* field, const char* option) {
    if (const std::string e = r.check(v); !e.empty()) fail(std::string(cli ? option : field) + ": " + e);
  };
  in(limits::seconds, s.seconds, "seconds", "--seconds");
  in(limits::rate, s.rate, "rate", "--rate");
  in(limits::log_rate, s.log_rate, "log_rate", "--log-rate");
  in(limits::progress, s.progress_interval, "progress_interval", "--progress");
  in(limits::disturbance, s.disturbance, "disturbance", "--disturbance");
  in(limits::noise, s.noise, "noise", "--noise");
  in(limits::watchdog, s.watchdog_deadline, "watchdog_deadline", "--watchdog");
  in(limits::stop_ramp, s.stop.ramp_seconds, "stop.ramp_seconds", "--stop-ramp");
  if (s.require_rt) {
    const char* what = cli ? "--require-rt" : "require_rt";
    if (!s.realtime)
      fail(std::string(what) + " needs the real-time loop" + (cli ? " (not --fast)" : " (realtime)"));
    if (!s.rt.enabled || s.rt.priority == 0)
      fail(std::string(what) + " needs SCHED_FIFO: " + (cli ? "--priority" : "rt.priority") +
           " must be in [1, 99], got " + std::to_string(s.rt.enabled ? s.rt.priority : 0));
    if (!s.rt.lock_memory)
      fail(std::string(what) +
           " needs the memory lock: " + (cli ? "not --no-mlock" : "rt.lock_memory = false"));
  }
  if (s.log_rate > s.rate)
    fail(cli ? "--log-rate " + g(s.log_rate) + " Hz is above --rate " + g(s.rate) + " Hz"
             : "log_rate " + g(s.log_rate) + " Hz is above rate " + g(s.rate) + " Hz");
  if (const double cycles = s.seconds * s.rate; cycles > limits::max_cycles)
    fail((cli ? "--seconds " + g(s.seconds) + " x --rate " : "seconds " + g(s.seconds) + " x rate ") +
         g(s.rate) + " Hz = " + g(cycles) + " cycles, at most " + g(limits::max_cycles));
  if (const double rows = s.seconds * s.log_rate; rows > limits::max_rows)
    fail((cli ? "--seconds " + g(s.seconds) + " x --log-rate " : "seconds " + g(s.seconds) + " x log_rate ") +
         g(s.log_rate) + " Hz = " + g(rows) + " rows of the time series, at most " + g(limits::max_rows) +
         " (lower the log rate)");
  const auto named = [&](const std::map<std::string, double>& m, const SettingRange& r, const char* field,
                         const char* option) {
    for (const auto& [name, v] : m) {
      if (name.empty()) fail(std::string(cli ? option : field) + ": an empty name");
      if (const std::string e = r.check(v); !e.empty())
        fail(std::string(cli ? option : field) + " " + name + ": " + e);
    }
  };
  named(s.gains, limits::gain, "gains", "--gain");
  named(s.uncertainty, limits::uncertainty, "uncertainty", "--uncertainty");
  // The command limits by kind, then per actuator (names are checked against the task by the loop).
  const CommandLimits& cl = s.limits;
  for (const auto& [v, field, option, r] :
       {std::tuple{cl.joint_velocity, "limits.joint_velocity", "--max-joint-velocity", limits::max_velocity},
        std::tuple{cl.joint_acceleration, "limits.joint_acceleration", "--max-joint-acceleration",
                   limits::max_acceleration},
        std::tuple{cl.wheel_velocity, "limits.wheel_velocity", "--max-wheel-velocity", limits::max_velocity},
        std::tuple{cl.wheel_acceleration, "limits.wheel_acceleration", "--max-wheel-acceleration",
                   limits::max_acceleration}})
    if (const std::string e = r.check(v); !e.empty()) fail(std::string(cli ? option : field) + ": " + e);
  for (const auto& [name, a] : cl.actuators) {
    if (name.empty()) fail(std::string(cli ? "--max-velocity" : "limits.actuators") + ": an empty name");
    // 0: the kind's limit; otherwise in range.
    if (const std::string e = limits::max_velocity.check(a.velocity); a.velocity != 0 && !e.empty())
      fail((cli ? "--max-velocity " : "limits.actuators.") + name + (cli ? ": " : ".velocity: ") + e);
    if (const std::string e = limits::max_acceleration.check(a.acceleration);
        a.acceleration != 0 && !e.empty())
      fail((cli ? "--max-acceleration " : "limits.actuators.") + name + (cli ? ": " : ".acceleration: ") + e);
  }
  // A teach value is finite and within the default coordinate span here; the loop checks it
  // against its feature coordinate's declared range (and unknown names) with the task.
  for (const auto& [name, v] : s.teach) {
    const SettingRange r{-kDefaultCoordinateSpan, kDefaultCoordinateSpan, false, "m or rad"};
    if (name.empty()) fail(std::string(cli ? "--teach" : "teach") + ": an empty name");
    if (const std::string e = r.check(v); !e.empty())
      fail(std::string(cli ? "--teach " : "teach ") + name + ": " + e);
  }
  for (const Blackout& b : s.blackouts) {
    const std::string what = cli ? "--blackout" : "blackouts";
    if (b.measurements.empty()) fail(what + ": names no measurement");
    for (const auto& m : b.measurements)
      if (m.empty()) fail(what + ": an empty measurement name");
    const std::string who = what + " " + b.measurements.front();
    if (const std::string e = limits::blackout.check(b.from); !e.empty()) fail(who + ": FROM " + e);
    if (const std::string e = limits::blackout.check(b.to); !e.empty()) fail(who + ": TO " + e);
    if (b.to < b.from) fail(who + ": TO " + g(b.to) + " s is before FROM " + g(b.from) + " s");
  }
  std::map<std::string, std::string> timed;  // measurement name -> the sensor timing naming it
  for (const sim::SensorTiming& st : s.sensor_timing) {
    const std::string what = cli ? "--sensor-timing" : "sensor_timing";
    if (st.measurements.empty()) fail(what + ": names no measurement");
    std::string names;
    for (const auto& m : st.measurements) {
      if (m.empty()) fail(what + ": an empty measurement name");
      names += (names.empty() ? "" : ",") + m;
    }
    const std::string who = what + " " + names;
    if (const std::string e = limits::sensor_rate.check(st.rate); !e.empty())
      fail(who + (cli ? ": RATE " : ": rate ") + e);
    if (st.rate > s.rate)
      fail(who + (cli ? ": RATE " : ": rate ") + g(st.rate) + " Hz is above " + (cli ? "--rate " : "rate ") +
           g(s.rate) + " Hz (a sensor is read once a cycle)");
    if (const std::string e = limits::sensor_latency.check(st.latency); !e.empty())
      fail(who + (cli ? ": LATENCY " : ": latency ") + e);
    for (const auto& m : st.measurements)
      if (const auto [it, added] = timed.emplace(m, names); !added)
        fail(who + ": '" + m + "' is already timed by " + what + " " + it->second +
             " (a measurement has one sensor timing)");
  }
  for (double v : s.start_offset)
    if (const std::string e = limits::start_offset.check(v); !e.empty()) fail("start_offset: " + e);
  if (s.ring_capacity < limits::min_ring_capacity || s.ring_capacity > limits::max_ring_capacity)
    fail(std::string(cli ? "--ring-capacity" : "ring_capacity") + ": must be in [" +
         std::to_string(limits::min_ring_capacity) + ", " + std::to_string(limits::max_ring_capacity) +
         "] records, got " + std::to_string(s.ring_capacity));
  if (s.rt.priority < 0 || s.rt.priority > limits::max_priority)
    fail(std::string(cli ? "--priority" : "rt.priority") + ": must be in [0, 99], got " +
         std::to_string(s.rt.priority));
  if (s.rt.cpu < realtime::kLastCpu || s.rt.cpu > limits::max_cpu)
    fail(std::string(cli ? "--cpu" : "rt.cpu") + ": must be in [-1, 4095] (or the last CPU), got " +
         std::to_string(s.rt.cpu));
}

double MeasurementHealth::valid_percent() const {
  const std::uint64_t n = valid_cycles + invalid_cycles;
  return n == 0 ? 100.0 : 100.0 * static_cast<double>(valid_cycles) / static_cast<double>(n);
}

double RunResult::at(size_t row, const std::string& name) const {
  for (size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name) return data[row * columns.size() + c];
  throw std::invalid_argument("no column '" + name + "'");
}

std::vector<double> RunResult::column(const std::string& name) const {
  std::vector<double> v;
  for (size_t r = 0; r < rows(); ++r) v.push_back(at(r, name));
  return v;
}

void write_csv(const RunResult& r, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  for (size_t c = 0; c < r.columns.size(); ++c) out << (c ? "," : "") << r.columns[c];
  out << "\n" << std::setprecision(10);
  for (size_t row = 0; row < r.rows(); ++row) {
    for (size_t c = 0; c < r.columns.size(); ++c) out << (c ? "," : "") << r.data[row * r.columns.size() + c];
    out << "\n";
  }
  if (!out) throw std::runtime_error("error writing " + path);
}

namespace {
using json::Json;

std::string fmt_ns(double ns) {
  char b[32];
  if (ns < 1e3)
    std::snprintf(b, sizeof b, "%.0f ns", ns);
  else if (ns < 1e6)
    std::snprintf(b, sizeof b, "%.1f us", ns / 1e3);
  else if (ns < 1e9)
    std::snprintf(b, sizeof b, "%.2f ms", ns / 1e6);
  else
    std::snprintf(b, sizeof b, "%.2f s", ns / 1e9);
  return b;
}

std::string summary_line(const char* what, const realtime::TimingSummary& t) {
  char b[256];
  std::snprintf(b, sizeof b,
                "%-16s min %9s  median %9s  p99 %9s  p99.9 %9s  max %9s  (mean %s, %llu cycles)\n", what,
                fmt_ns(static_cast<double>(t.min)).c_str(), fmt_ns(static_cast<double>(t.median)).c_str(),
                fmt_ns(static_cast<double>(t.p99)).c_str(), fmt_ns(static_cast<double>(t.p999)).c_str(),
                fmt_ns(static_cast<double>(t.max)).c_str(), fmt_ns(t.mean).c_str(),
                static_cast<unsigned long long>(t.count));
  return b;
}

// Coarse buckets of the fine histogram for the terminal (a fine bin counts where its lower
// edge falls).
std::string coarse_histogram(const char* what, const std::vector<std::array<std::int64_t, 3>>& bins) {
  static constexpr std::int64_t edges[] = {5'000,   10'000,    20'000,    50'000,    100'000,   200'000,
                                           500'000, 1'000'000, 2'000'000, 5'000'000, 10'000'000};
  constexpr int n = sizeof edges / sizeof edges[0];
  std::int64_t counts[n + 1] = {};
  for (const auto& b : bins) {
    int k = 0;
    while (k < n && b[0] >= edges[k]) ++k;
    counts[k] += b[2];
  }
  std::string o = std::string("  ") + what + ":";
  for (int k = 0; k <= n; ++k) {
    if (counts[k] == 0) continue;
    o += k < n ? " <" + fmt_ns(static_cast<double>(edges[k]))
               : " >=" + fmt_ns(static_cast<double>(edges[n - 1]));
    o += " " + std::to_string(counts[k]) + ";";
  }
  if (!o.empty() && o.back() == ';') o.pop_back();
  return o + "\n";
}

Json json_summary(const realtime::TimingSummary& t) {
  return Json{{"count", t.count}, {"min", t.min}, {"median", t.median}, {"p99", t.p99},
              {"p999", t.p999},   {"max", t.max}, {"mean", t.mean}};
}

Json json_bins(const std::vector<std::array<std::int64_t, 3>>& bins) {
  Json a = Json::array();
  for (const auto& b : bins) a.push_back(Json::array({b[0], b[1], b[2]}));
  return a;
}

Json json_grant(const realtime::GrantItem& g) {
  return Json{{"requested", g.requested}, {"granted", g.granted}, {"detail", g.detail}, {"error", g.error}};
}

Json measurements_json(const std::vector<MeasurementHealth>& ms) {
  Json a = Json::array();
  for (const auto& m : ms) {
    Json invalid = Json::array();
    for (const auto& i : m.invalid) invalid.push_back(Json::array({i.from, i.to >= 0 ? Json(i.to) : Json()}));
    a.push_back(Json{{"name", m.name},
                     {"source", m.source},
                     {"valid_cycles", m.valid_cycles},
                     {"invalid_cycles", m.invalid_cycles},
                     {"stale_cycles", m.stale_cycles},
                     {"max_age_s", m.max_age},
                     {"median_age_s", m.median_age},
                     {"invalid", invalid},
                     {"more_intervals", m.more_intervals}});
  }
  return a;
}

std::string names_text(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

/// "measurement d.range (laser.range): invalid 12.340-13.100 s, 20.000-end; valid 97.5 % of
/// cycles, max age 0.020 s" for a measurement that was invalid or stale at times, else "".
std::string measurement_line(const MeasurementHealth& m) {
  if (m.invalid_cycles == 0 && m.stale_cycles == 0) return "";
  std::string o = "measurement " + m.name + " (" + m.source + "):";
  char b[96];
  if (m.invalid_cycles > 0) {
    o += " invalid";
    for (std::size_t k = 0; k < m.invalid.size(); ++k) {
      const auto& i = m.invalid[k];
      if (i.to >= 0)
        std::snprintf(b, sizeof b, "%s %.3f-%.3f s", k ? "," : "", i.from, i.to);
      else
        std::snprintf(b, sizeof b, "%s %.3f-end", k ? "," : "", i.from);
      o += b;
    }
    if (m.more_intervals > 0) o += ", ... and " + std::to_string(m.more_intervals) + " more";
    o += ";";
  }
  if (m.stale_cycles > 0) o += " stale " + std::to_string(m.stale_cycles) + " cycles (too old to use);";
  std::snprintf(b, sizeof b, " valid %.1f %% of cycles, max age %.3f s\n", m.valid_percent(), m.max_age);
  return o + b;
}

/// "measurements: 8 bound (a.force_z <- ft.fz, ...), all valid throughout" (or "..., 2 invalid at
/// times (b.u, b.v)"), then "; 3 read from chi_q (...)" for robot coordinates bound to no sensor.
std::string measurements_text(const std::vector<MeasurementHealth>& ms) {
  if (ms.empty()) return "";
  std::vector<std::string> bound, from_q, invalid, stale;
  for (const auto& m : ms) {
    if (m.source == "chi_q")
      from_q.push_back(m.name);
    else
      bound.push_back(m.name + " <- " + m.source);
    if (m.invalid_cycles > 0) invalid.push_back(m.name);
    if (m.stale_cycles > 0) stale.push_back(m.name);
  }
  std::string o;
  for (const auto& m : ms) o += measurement_line(m);
  o += "measurements: " + std::to_string(bound.size()) + " bound";
  if (!bound.empty()) o += " (" + names_text(bound) + ")";
  if (invalid.empty())
    o += ", all valid throughout";
  else
    o += ", " + std::to_string(invalid.size()) + " invalid at times (" + names_text(invalid) + ")";
  if (!stale.empty())
    o += ", " + std::to_string(stale.size()) + " stale at times (" + names_text(stale) + ")";
  if (!from_q.empty())
    o += "; " + std::to_string(from_q.size()) + " read from chi_q (" + names_text(from_q) + ")";
  return o + "\n";
}

std::string watchdog_text(const realtime::RunnerReport& p) {
  if (p.io_deadline_ns <= 0) return "off";
  std::string s = "deadline " + fmt_ns(static_cast<double>(p.io_deadline_ns)) + " on each read and write, ";
  if (p.faults == 0) return s + "no fault";
  const auto& e = p.first_fault;
  char b[256];
  std::snprintf(b, sizeof b,
                "FAULT %s (first: %s in cycle %llu, %s after the call began, raised by the %s; "
                "drives commanded to zero)",
                realtime::runner_faults_text(p.faults).c_str(), realtime::runner_faults_text(e.fault).c_str(),
                static_cast<unsigned long long>(e.cycle),
                fmt_ns(static_cast<double>(e.detected_ns - e.phase_start_ns)).c_str(),
                e.by_monitor ? "watchdog thread" : "cycle thread");
  return s + b;
}

Json realtime_json(const RunResult& r) {
  const auto& rt = r.realtime;
  if (!rt.enabled) return nullptr;
  const auto& p = rt.report;
  const auto& g = p.grant;
  Json o;
  o["period_ns"] = p.period_ns;
  o["overrun_policy"] = realtime::to_string(p.policy);
  o["cycles"] = p.cycles;
  o["periods"] = p.periods;
  o["overruns"] = p.overruns;
  o["missed_periods"] = p.missed_periods;
  o["latency_ns"] = json_summary(p.latency);
  o["compute_ns"] = json_summary(p.compute);
  o["ring"] = Json{{"capacity", p.ring_capacity},
                   {"pushed", p.ring_pushed},
                   {"dropped", p.ring_dropped},
                   {"rows_logged", rt.rows_from_ring}};
  o["watchdog"] = Json{{"deadline_ns", p.io_deadline_ns}, {"faults", p.faults}, {"text", watchdog_text(p)}};
  o["granted"] = Json{{"complete", g.complete()},
                      {"root", g.is_root},
                      {"sched_fifo", json_grant(g.scheduler)},
                      {"affinity", json_grant(g.affinity)},
                      {"mlockall", json_grant(g.memory_lock)},
                      {"stack_prefault", json_grant(g.stack_prefault)},
                      {"heap_prefault", json_grant(g.heap_prefault)},
                      {"watchdog_sched_fifo", json_grant(g.watchdog_scheduler)}};
  o["latency_histogram"] = json_bins(rt.latency_bins);
  o["compute_histogram"] = json_bins(rt.compute_bins);
  return o;
}
}  // namespace

std::string timing_text(const RunResult& r) {
  const auto& rt = r.realtime;
  if (!rt.enabled) return "timing: --fast (simulated time as fast as possible, not paced in real time)\n";
  const auto& p = rt.report;
  std::ostringstream o;
  char b[320];
  o << "real-time set-up: " << p.grant.summary() << "\n";
  std::snprintf(b, sizeof b,
                "schedule: period %s (%.6g Hz), %llu periods, %llu cycles; overrun policy %s: %llu overruns, "
                "%llu missed periods\n",
                fmt_ns(static_cast<double>(p.period_ns)).c_str(), 1e9 / static_cast<double>(p.period_ns),
                static_cast<unsigned long long>(p.periods), static_cast<unsigned long long>(p.cycles),
                realtime::to_string(p.policy), static_cast<unsigned long long>(p.overruns),
                static_cast<unsigned long long>(p.missed_periods));
  o << b;
  o << summary_line("wake-up latency", p.latency);
  o << coarse_histogram("latency histogram", rt.latency_bins);
  o << summary_line("compute time", p.compute);
  o << coarse_histogram("compute histogram", rt.compute_bins);
  std::snprintf(
      b, sizeof b,
      "ring: %llu records handed over, %llu dropped (capacity %llu); %llu time-series rows logged from it\n",
      static_cast<unsigned long long>(p.ring_pushed), static_cast<unsigned long long>(p.ring_dropped),
      static_cast<unsigned long long>(p.ring_capacity), static_cast<unsigned long long>(rt.rows_from_ring));
  o << b;
  o << "watchdog: " << watchdog_text(p) << "\n";
  return o.str();
}

std::string summary_json(const RunResult& r) {
  Json o;
  o["version"] = version_text();
  o["task"] = r.task;
  o["converged"] = r.converged;
  o["seconds"] = r.seconds;
  o["cycles"] = r.cycles;
  o["faults"] = r.faults;
  o["max_loop_residual"] = r.max_loop_residual;
  o["max_true_loop_residual"] = r.max_true_loop_residual;
  Json outputs = Json::array();
  for (const auto& x : r.outputs)
    outputs.push_back(
        Json{{"name", x.name},
             {"unit", x.unit},
             {"reference", x.reference},
             {"final", x.final},
             {"error", x.error},
             {"tolerance", x.tolerance},
             {"converged", x.converged},
             {"time_to_converge", x.time_to_converge >= 0 ? Json(x.time_to_converge) : Json()}});
  o["outputs"] = outputs;
  Json estimated = Json::array();
  for (size_t i = 0; i < r.estimated.size(); ++i)
    estimated.push_back(
        Json{{"name", r.estimated[i]}, {"estimate", r.estimate_final[i]}, {"true", r.estimate_true[i]}});
  o["estimated"] = estimated;
  o["notes"] = r.notes;
  o["mode"] = r.realtime.enabled ? "realtime" : "fast";
  o["realtime"] = realtime_json(r);
  const auto& h = r.hardware;
  o["hardware"] = Json{{"backend", h.backend},
                       {"config", h.config},
                       {"start_move_seconds", h.start_move_seconds},
                       {"loop_start_monotonic_s",
                        h.loop_start_ns > 0 ? Json(1e-9 * static_cast<double>(h.loop_start_ns)) : Json()},
                       {"drive_positions", h.drive_positions},
                       {"fault", h.fault.empty() ? Json() : Json(h.fault)},
                       {"stop_sequence_ok", h.stop_sequence_ok}};
  const auto& st = r.stop;
  o["stop"] = st.requested ? Json{{"by", st.by},
                                  {"t", st.t},
                                  {"ramp_seconds", st.ramp},
                                  {"quick", st.quick},
                                  {"quick_t", st.quick_t >= 0 ? Json(st.quick_t) : Json()},
                                  {"ended", st.ended}}
                           : Json();
  o["measurements"] = measurements_json(r.measurements);
  return json::line(o);
}

std::string summary_text(const RunResult& r) {
  std::ostringstream o;
  o << version_text() << "\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-14s %12s %12s %12s %10s %12s\n", "output", "reference", "final",
                "error", "tolerance", "converged");
  o << line;
  for (const auto& x : r.outputs) {
    char t[32];
    if (x.time_to_converge >= 0)
      std::snprintf(t, sizeof t, "at %.2f s", x.time_to_converge);
    else
      std::snprintf(t, sizeof t, "no");
    std::snprintf(line, sizeof line, "%-14s %12.6g %12.6g %12.3e %10.3g %12s\n", x.name.c_str(), x.reference,
                  x.final, x.error, x.tolerance, t);
    o << line;
  }
  for (size_t i = 0; i < r.estimated.size(); ++i) {
    std::snprintf(line, sizeof line, "estimate %-22s %10.6f (true %10.6f)\n", r.estimated[i].c_str(),
                  r.estimate_final[i], r.estimate_true[i]);
    o << line;
  }
  std::snprintf(line, sizeof line,
                "%s: %s after %.2f s (%d cycles), faults 0x%x, worst |l| of chi_f_hat %.2e\n", r.task.c_str(),
                r.converged ? "converged" : "NOT converged", r.seconds, r.cycles, r.faults,
                r.max_loop_residual);
  o << line;
  for (const auto& n : r.notes) o << "  " << n << "\n";
  o << measurements_text(r.measurements);
  if (!r.hardware.config.empty()) {
    o << "hardware: " << r.hardware.backend << " (" << r.hardware.config << ")";
    if (r.hardware.start_move_seconds > 0) {
      std::snprintf(line, sizeof line, ", moved to the start pose in %.2f s", r.hardware.start_move_seconds);
      o << line;
    }
    if (r.hardware.loop_start_ns > 0) {  // to correlate with other processes' logs (HIL)
      std::snprintf(line, sizeof line, ", loop t = 0 at CLOCK_MONOTONIC %.6f s",
                    1e-9 * static_cast<double>(r.hardware.loop_start_ns));
      o << line;
    }
    o << ", last drive positions (rad):";
    for (double p : r.hardware.drive_positions) {
      std::snprintf(line, sizeof line, " %.7f", p);
      o << line;
    }
    o << "\n";
  }
  if (!r.hardware.fault.empty()) o << "hardware fault: " << r.hardware.fault << "\n";
  if (!r.hardware.stop_sequence_ok) o << "hardware: the stop sequence did NOT complete\n";
  return o.str();
}

}  // namespace tasc::loop
