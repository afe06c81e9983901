#include <tasc/hal/yaml_reader.hpp>
#include <tasc/loop/cell_config.hpp>
#include <tasc/loop/log.hpp>
#include <tasc/task.hpp>  // kDefaultCoordinateSpan

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace tasc::loop {

namespace {

std::string g(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class CellParser : public hal::yaml::Reader {
 public:
  CellParser(const std::string& source, CellConfig& c) : Reader(source), c_(c) {}

  void parse(const YAML::Node& root) {
    guard([&] {
      fields(root);
      return 0;
    });
  }

 private:
  CellConfig& c_;

  void mark(const YAML::Node& n, const std::string& field) {
    c_.positions[field] = {n.Mark().line + 1, n.Mark().column + 1};
  }

  double num(const YAML::Node& n, const std::string& field, const SettingRange& r) {
    return number(n, field, r.lo, r.hi, r.lo_open, r.unit);
  }

  /// A mapping name -> number in `r` (gains, teach, uncertainty).
  std::map<std::string, double> named_numbers(const YAML::Node& n, const std::string& field,
                                              const SettingRange& r) {
    field_ = field;
    if (!n.IsMap()) fail(n, field, "expected a mapping NAME: VALUE");
    std::map<std::string, double> out;
    for (const auto& kv : n) {
      const std::string k = name(kv.first, field);
      const std::string f = join(field, k);
      if (out.count(k)) fail(kv.first, f, "given twice");
      mark(kv.first, f);
      out[k] = num(kv.second, f, r);
    }
    return out;
  }

  /// A name or a non-empty list of names.
  std::vector<std::string> names(const YAML::Node& n, const std::string& field) {
    field_ = field;
    if (n.IsScalar()) return {name(n, field)};
    if (!n.IsSequence() || n.size() == 0) fail(n, field, "expected a name or a non-empty list of names");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < n.size(); ++i)
      out.push_back(name(n[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }

  const YAML::Node list(const YAML::Node& n, const std::string& field) {
    field_ = field;
    if (!n.IsSequence()) fail(n, field, "expected a list");
    return n;
  }

  void fields(const YAML::Node& root) {
    RunSettings& s = c_.settings;
    if (!root.IsMap()) {
      if (root.IsNull())
        throw hal::ConfigError(source() + ":1:1: error: the cell file is empty (expected a mapping)");
      fail(root, "", "expected a mapping (task, rate, hal, realtime, ...)");
    }
    require_map(root, "",
                {"task", "seconds", "rate", "log_rate", "hal", "realtime", "gains", "teach", "world",
                 "estimate", "dds", "logging", "start", "stop", "limits"});
    for (const auto& kv : root) mark(kv.first, kv.first.Scalar());
    if (const auto v = root["task"]) s.task = name(v, "task");
    if (const auto v = root["seconds"]) s.seconds = num(v, "seconds", limits::seconds);
    if (const auto v = root["rate"]) s.rate = num(v, "rate", limits::rate);
    if (const auto v = root["log_rate"]) {
      s.log_rate = num(v, "log_rate", limits::log_rate);
      if (s.log_rate > s.rate) fail(v, "log_rate", "above the rate, " + g(s.rate) + " Hz");
    }
    const auto at = [&](const char* key) { return root[key] ? root[key] : root; };
    if (const double cycles = s.seconds * s.rate; cycles > limits::max_cycles)
      fail(at("seconds"), "seconds",
           g(s.seconds) + " s x rate " + g(s.rate) + " Hz = " + g(cycles) + " cycles, at most " +
               g(limits::max_cycles));
    if (const double rows = s.seconds * s.log_rate; rows > limits::max_rows)
      fail(at("seconds"), "seconds",
           g(s.seconds) + " s x log_rate " + g(s.log_rate) + " Hz = " + g(rows) +
               " rows of the time series, at most " + g(limits::max_rows) + " (lower log_rate)");
    if (const auto v = root["hal"]) hal(v);
    if (const auto v = root["realtime"]) realtime(v);
    if (const auto v = root["gains"]) s.gains = named_numbers(v, "gains", limits::gain);
    if (const auto v = root["limits"]) command_limits(v);
    if (const auto v = root["teach"])
      s.teach =
          named_numbers(v, "teach", {-kDefaultCoordinateSpan, kDefaultCoordinateSpan, false, "m or rad"});
    if (const auto v = root["world"]) world(v);
    if (const auto v = root["estimate"]) s.estimate = names(v, "estimate");
    if (const auto v = root["dds"]) dds(v);
    if (const auto v = root["logging"]) {
      require_map(v, "logging", {"level", "out", "plots", "json", "progress"});
      if (const auto x = v["level"])
        c_.logging.level = choice<LogLevel>(x, "logging.level",
                                            {{"error", LogLevel::error},
                                             {"warn", LogLevel::warn},
                                             {"info", LogLevel::info},
                                             {"debug", LogLevel::debug}});
      if (const auto x = v["out"]) c_.logging.out = text(x, "logging.out");
      if (const auto x = v["plots"]) c_.logging.plots = boolean(x, "logging.plots");
      if (const auto x = v["json"]) c_.logging.json = boolean(x, "logging.json");
      if (const auto x = v["progress"]) s.progress_interval = num(x, "logging.progress", limits::progress);
    }
    if (const auto v = root["start"]) {
      require_map(v, "start", {"confirm"});
      if (const auto x = v["confirm"]) c_.confirm_start = boolean(x, "start.confirm");
    }
    if (const auto v = root["stop"]) {
      require_map(v, "stop", {"ramp_s", "quick_stop"});
      if (const auto x = v["ramp_s"]) s.stop.ramp_seconds = num(x, "stop.ramp_s", limits::stop_ramp);
      if (const auto x = v["quick_stop"]) s.stop.quick_stop = boolean(x, "stop.quick_stop");
    }
  }

  void command_limits(const YAML::Node& v) {
    CommandLimits& l = c_.settings.limits;
    require_map(
        v, "limits",
        {"joint_velocity", "joint_acceleration", "wheel_velocity", "wheel_acceleration", "actuators"});
    if (const auto x = v["joint_velocity"])
      l.joint_velocity = num(x, "limits.joint_velocity", limits::max_velocity);
    if (const auto x = v["joint_acceleration"])
      l.joint_acceleration = num(x, "limits.joint_acceleration", limits::max_acceleration);
    if (const auto x = v["wheel_velocity"])
      l.wheel_velocity = num(x, "limits.wheel_velocity", limits::max_velocity);
    if (const auto x = v["wheel_acceleration"])
      l.wheel_acceleration = num(x, "limits.wheel_acceleration", limits::max_acceleration);
    if (const auto a = v["actuators"]) {
      field_ = "limits.actuators";
      if (!a.IsMap()) fail(a, "limits.actuators", "expected a mapping ACTUATOR: {velocity, acceleration}");
      l.actuators.clear();
      for (const auto& kv : a) {
        const std::string k = name(kv.first, "limits.actuators");
        const std::string f = join("limits.actuators", k);
        if (l.actuators.count(k)) fail(kv.first, f, "given twice");
        mark(kv.first, f);
        require_map(kv.second, f, {"velocity", "acceleration"});
        if (kv.second.size() == 0) fail(kv.second, f, "names neither velocity nor acceleration");
        ActuatorLimit& al = l.actuators[k];
        if (const auto x = kv.second["velocity"]) al.velocity = num(x, f + ".velocity", limits::max_velocity);
        if (const auto x = kv.second["acceleration"])
          al.acceleration = num(x, f + ".acceleration", limits::max_acceleration);
      }
    }
  }

  void hal(const YAML::Node& v) {
    RunSettings& s = c_.settings;
    field_ = "hal";
    if (v.IsMap()) {
      c_.hal_inline = true;
      s.hal = std::make_shared<const hal::HalConfig>(hal::parse_hal_config(v, source(), "hal"));
      s.hal_config = source();
      return;
    }
    if (!v.IsScalar() || v.Scalar().empty())
      fail(v, "hal",
           "expected the path of a hardware file (relative to the cell file) or a mapping (inline)");
    std::filesystem::path p(v.Scalar());
    if (p.is_relative()) p = std::filesystem::path(source()).parent_path() / p;
    c_.hal_file = p.lexically_normal().string();
    std::error_code ec;
    if (std::filesystem::equivalent(c_.hal_file, source(), ec))
      fail(v, "hal", "is the cell file itself: name a hardware file, or give the section inline");
    // A file that cannot be read is the cell's error (at `hal:`); one that is wrong is the hal file's.
    std::string text;
    try {
      text = hal::read_config_file(c_.hal_file);
    } catch (const hal::ConfigError& e) {
      fail(v, "hal", e.what());
    }
    s.hal = std::make_shared<const hal::HalConfig>(hal::parse_hal_config(text, c_.hal_file));
    s.hal_config = c_.hal_file;
  }

  void realtime(const YAML::Node& v) {
    RunSettings& s = c_.settings;
    require_map(v, "realtime",
                {"paced", "priority", "cpu", "mlock", "watchdog", "overrun", "require", "ring_capacity"});
    if (const auto x = v["paced"]) c_.paced = boolean(x, "realtime.paced");
    if (const auto x = v["priority"])
      s.rt.priority = static_cast<int>(integer(x, "realtime.priority", 0, limits::max_priority));
    if (const auto x = v["cpu"]) s.rt.cpu = static_cast<int>(integer(x, "realtime.cpu", -1, limits::max_cpu));
    if (const auto x = v["mlock"]) s.rt.lock_memory = boolean(x, "realtime.mlock");
    if (const auto x = v["watchdog"]) s.watchdog_deadline = num(x, "realtime.watchdog", limits::watchdog);
    if (const auto x = v["overrun"])
      s.overrun = choice<realtime::OverrunPolicy>(
          x, "realtime.overrun",
          {{"skip", realtime::OverrunPolicy::skip}, {"immediate", realtime::OverrunPolicy::immediate}});
    if (const auto x = v["require"]) s.require_rt = boolean(x, "realtime.require");
    if (const auto x = v["ring_capacity"])
      s.ring_capacity = static_cast<std::size_t>(integer(x, "realtime.ring_capacity",
                                                         static_cast<long long>(limits::min_ring_capacity),
                                                         static_cast<long long>(limits::max_ring_capacity)));
  }

  void world(const YAML::Node& v) {
    RunSettings& s = c_.settings;
    require_map(
        v, "world",
        {"seed", "disturbance", "noise", "uncertainty", "blackouts", "sensor_timing", "start_offset"});
    if (const auto x = v["seed"]) s.seed = unsigned_integer(x, "world.seed");
    if (const auto x = v["disturbance"]) s.disturbance = num(x, "world.disturbance", limits::disturbance);
    if (const auto x = v["noise"]) s.noise = num(x, "world.noise", limits::noise);
    if (const auto x = v["uncertainty"])
      s.uncertainty = named_numbers(x, "world.uncertainty", limits::uncertainty);
    if (const auto x = v["blackouts"]) {
      s.blackouts.clear();
      const YAML::Node l = list(x, "world.blackouts");
      for (std::size_t i = 0; i < l.size(); ++i) {
        const std::string f = "world.blackouts[" + std::to_string(i) + "]";
        const YAML::Node b = l[i];
        require_map(b, f, {"measurements", "from", "to"});
        mark(b, f);
        Blackout out;
        for (const char* key : {"measurements", "from", "to"})
          if (!b[key]) fail(b, f + "." + key, "missing");
        out.measurements = names(b["measurements"], f + ".measurements");
        out.from = num(b["from"], f + ".from", limits::blackout);
        out.to = num(b["to"], f + ".to", limits::blackout);
        if (out.to < out.from) fail(b["to"], f + ".to", "before from (" + g(out.from) + " s)");
        s.blackouts.push_back(out);
      }
    }
    if (const auto x = v["sensor_timing"]) {
      s.sensor_timing.clear();
      const YAML::Node l = list(x, "world.sensor_timing");
      for (std::size_t i = 0; i < l.size(); ++i) {
        const std::string f = "world.sensor_timing[" + std::to_string(i) + "]";
        const YAML::Node t = l[i];
        require_map(t, f, {"measurements", "rate", "latency"});
        mark(t, f);
        sim::SensorTiming out;
        if (!t["measurements"]) fail(t, f + ".measurements", "missing");
        out.measurements = names(t["measurements"], f + ".measurements");
        if (!t["rate"]) fail(t, f + ".rate", "missing");
        out.rate = num(t["rate"], f + ".rate", limits::sensor_rate);
        if (out.rate > s.rate) fail(t["rate"], f + ".rate", "above the rate, " + g(s.rate) + " Hz");
        if (const auto y = t["latency"]) out.latency = num(y, f + ".latency", limits::sensor_latency);
        s.sensor_timing.push_back(out);
      }
    }
    if (const auto x = v["start_offset"]) {
      const YAML::Node l = list(x, "world.start_offset");
      s.start_offset.clear();
      for (std::size_t i = 0; i < l.size(); ++i)
        s.start_offset.push_back(
            num(l[i], "world.start_offset[" + std::to_string(i) + "]", limits::start_offset));
    }
  }

  void dds(const YAML::Node& v) {
    CellDds& d = c_.dds;
    require_map(v, "dds",
                {"enabled", "domain", "interface", "namespace", "config", "commands", "diagnostics_period",
                 "reference_span", "gain_max"});
    if (const auto x = v["enabled"]) d.enabled = boolean(x, "dds.enabled");
    if (const auto x = v["domain"])
      d.domain = static_cast<int>(integer(x, "dds.domain", 0, limits::max_dds_domain));
    if (const auto x = v["interface"]) d.interface = text(x, "dds.interface");
    if (const auto x = v["namespace"]) d.ns = text(x, "dds.namespace");
    if (const auto x = v["config"]) d.config = text(x, "dds.config");
    if (const auto x = v["commands"]) d.commands = boolean(x, "dds.commands");
    if (const auto x = v["diagnostics_period"])
      d.diagnostics_period = num(x, "dds.diagnostics_period", limits::dds_diagnostics_period);
    if (const auto x = v["reference_span"])
      d.reference_span = num(x, "dds.reference_span", limits::dds_reference_span);
    if (const auto x = v["gain_max"]) d.gain_max = num(x, "dds.gain_max", limits::gain);
    if (d.commands.value_or(false) && !d.enabled.value_or(false))
      fail(v["commands"], "dds.commands", "needs 'enabled: true'");
  }
};

}  // namespace

std::string CellConfig::error_prefix(const std::string& field) const {
  std::pair<int, int> at{1, 1};
  for (std::string f = field;; f = f.substr(0, f.rfind('.'))) {
    if (const auto it = positions.find(f); it != positions.end()) {
      at = it->second;
      break;
    }
    if (f.find('.') == std::string::npos) break;
  }
  return source + ":" + std::to_string(at.first) + ":" + std::to_string(at.second) + ": error: field '" +
         field + "': ";
}

CellConfig parse_cell_config(std::string_view text, const std::string& source, const RunSettings& base) {
  CellConfig c;
  c.source = source;
  c.settings = base;
  CellParser p(source, c);
  p.parse(p.load(text));
  // The checks across settings (those with a line are made above): any other is the file's.
  try {
    RunSettings as_run =
        c.settings;  // as `tasc run` runs it: paced in real time unless realtime.paced is false
    as_run.realtime = c.paced.value_or(true);
    validate(as_run);
  } catch (const std::invalid_argument& e) {
    throw hal::ConfigError(source + ":1:1: error: " + e.what());
  }
  return c;
}

CellConfig load_cell_config(const std::string& path, const RunSettings& base) {
  return parse_cell_config(hal::yaml::read_file(path, "cell configuration file", kMaxCellFileBytes), path,
                           base);
}

}  // namespace tasc::loop
