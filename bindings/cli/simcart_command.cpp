// `tasc simcart`: the simulated cart on a CAN interface with the true world behind its sensors.
// The drives and the CANopen sensor nodes of the hardware configuration play on the bus as in
// tasc-simcart (hal/tools/simcart_runner.hpp: fault injection, --record checks); the sensor
// nodes' values are what the true world (kernel/sim BusCell: the same world settings as the
// kernel's run) reads with the robot where the drives are, and each `kind: dds` sensor is a
// simulated vision process publishing its values over DDS at a frame rate and latency
// (--vision-rate, --vision-latency), each frame with its capture stamp.
#include "simcart_command.hpp"

#include "dds_commands.hpp"
#include "options.hpp"

#include <tasc/dds/measurement.hpp>
#include <tasc/loop/settings.hpp>
#include <tasc/sim/bus_cell.hpp>
#include <tasc/tasks/dispatch.hpp>

#include <simcart_runner.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tasc::cli {

namespace {

struct SimcartCommandOptions {
  hal::tools::SimcartOptions cart;
  loop::RunSettings run;  // the world's settings (the same options as `tasc run`)
  WorldOptions world;
  dds::NetworkSettings network;
  double vision_rate = 30, vision_latency = 0.040;
};

constexpr loop::SettingRange kVisionRate = loop::limits::sensor_rate;
constexpr loop::SettingRange kVisionLatency = loop::limits::sensor_latency;

constexpr const char* kVisionCommands =
    "vision sensors: vision-stop SENSOR (no frames), vision-stale SENSOR MS (stamps MS older), vision-clear "
    "[SENSOR]";

template <class Task>
class WorldOnBus final : public hal::tools::SimcartWorld {
 public:
  WorldOnBus(const hal::HalConfig& config, const sim::WorldSettings& ws, const SimcartCommandOptions& o)
      : config_(config), world_(ws), cell_(world_, config) {
    for (const auto& s : config.sensors) {
      if (s.kind != hal::SensorKind::dds) continue;
      Vision v;
      v.sensor = s.name;
      dds::MeasurementStream st;
      st.network = o.network;
      st.sensor = s.name;
      st.topic = s.topic;
      st.values = s.value_names;
      for (const auto& n : s.value_names) v.measurement.push_back(cell_.measurement_of(s.name, n));
      v.values.assign(s.value_names.size(), 0.0);
      v.valid = std::make_unique<bool[]>(s.value_names.size());
      v.publisher = std::make_unique<dds::DdsMeasurementPublisher>(st);
      v.topic = v.publisher->topic();
      vision_.push_back(std::move(v));
    }
  }

  void attach(hal::canopen::SimulatedDriveSet& drives, std::int64_t /*t0_ns*/) override {
    drives_ = &drives;
    positions_.assign(static_cast<size_t>(drives.size()), 0.0);
    for (int k = 0; k < drives.sensor_count(); ++k) {
      hal::canopen::SimulatedSensorNode& node = drives.sensor(k);
      const hal::SensorConfig* sc = config_.sensor(node.name());
      std::vector<int> m;
      for (const auto& v : sc->values) m.push_back(cell_.measurement_of(sc->name, v.name));
      // On every SYNC: the world's readings now; an invalid one (the world cannot see) keeps the
      // last value, as a real sensor goes on sending.
      node.set_provider([this, m](std::int64_t now_ns, std::span<double> values) {
        refresh(now_ns);
        for (size_t i = 0; i < values.size() && i < m.size(); ++i)
          if (m[i] >= 0)
            if (const auto r = cell_.reading(m[i]); r.valid) values[i] = r.value;
      });
    }
  }

  void tick(std::int64_t now_ns) override {
    refresh(now_ns);
    for (auto& v : vision_) {
      if (v.stopped) continue;
      // A new frame: the stamp of the vision's measurements changed.
      std::int64_t stamp = 0;
      bool any = false;
      for (size_t i = 0; i < v.measurement.size(); ++i) {
        if (v.measurement[i] < 0) continue;
        const auto r = cell_.reading(v.measurement[i]);
        stamp = r.stamp_ns;
        v.values[i] = r.valid ? r.value : 0.0;
        v.valid[i] = r.valid;
        any = any || r.valid;
      }
      if (!any || stamp == v.last_stamp) continue;
      v.last_stamp = stamp;
      const std::int64_t sent = stamp - v.stale_ns;
      if (sent <= 0) continue;
      v.publisher->publish(sent, v.values, std::span<const bool>(v.valid.get(), v.values.size()));
      ++v.frames;
    }
  }

  std::optional<std::string> command(const std::string& line, std::int64_t /*now_ns*/) override {
    std::istringstream in(line);
    std::string verb, sensor;
    in >> verb;
    if (verb == "clear") {  // the drives' and nodes' clear too
      if (!(in >> sensor))
        for (auto& v : vision_) v.stopped = false, v.stale_ns = 0;
      return std::nullopt;
    }
    if (verb.rfind("vision-", 0) != 0) return std::nullopt;
    if (!(in >> sensor) && verb != "vision-clear") return "'" + verb + "' needs a vision sensor's name";
    Vision* v = nullptr;
    for (auto& x : vision_)
      if (x.sensor == sensor) v = &x;
    if (!v && !sensor.empty()) return "no vision sensor '" + sensor + "' (kind dds) in " + config_.source;
    if (verb == "vision-stop") {
      v->stopped = true;
      return "";
    }
    if (verb == "vision-stale") {
      double ms = 0;
      if (!(in >> ms) || !std::isfinite(ms) || ms < 0 || ms > 1e6)
        return "'vision-stale SENSOR MS' needs MS, a number in [0, 1e6]";
      v->stale_ns = static_cast<std::int64_t>(ms * 1e6);
      return "";
    }
    if (verb == "vision-clear") {
      for (auto& x : vision_)
        if (!v || &x == v) x.stopped = false, x.stale_ns = 0;
      return "";
    }
    return "unknown command '" + verb + "' (" + kVisionCommands + ")";
  }

  std::string describe() const override {
    std::string d = "the true world of task " + std::string(Task::info().name) + " behind the sensors";
    for (const auto& s : config_.sensors) {
      if (s.kind == hal::SensorKind::canopen) {
        d += "; node " + std::to_string(s.node_id) + " '" + s.name + "'";
        for (const auto& v : s.values) {
          const int m = cell_.measurement_of(s.name, v.name);
          d += " " + v.name + "<-" + (m >= 0 ? Task::info().measurements[static_cast<size_t>(m)].name : "0");
        }
      }
    }
    for (const auto& v : vision_) {
      char b[160];
      std::snprintf(b, sizeof b, "; vision '%s' on %s", v.sensor.c_str(), v.topic.c_str());
      d += b;
    }
    return d;
  }

  void report(std::ostream& out) override {
    for (const auto& v : vision_)
      out << "tasc-simcart: vision '" << v.sensor << "' published " << v.frames << " frames on " << v.topic
          << " (" << v.publisher->matched() << " readers matched at the end)\n";
  }

 private:
  struct Vision {
    std::string sensor, topic;
    std::vector<int> measurement;  // per value, -1: not bound (0, invalid)
    std::vector<double> values;
    std::unique_ptr<bool[]> valid;
    std::unique_ptr<dds::DdsMeasurementPublisher> publisher;
    std::int64_t last_stamp = 0, stale_ns = 0;
    bool stopped = false;
    std::uint64_t frames = 0;
  };

  // The world at now (once per time stamp): the drives' positions, the true chi_q, the readings.
  void refresh(std::int64_t now_ns) {
    if (now_ns == last_ns_) return;
    last_ns_ = now_ns;
    for (int i = 0; i < drives_->size(); ++i)
      positions_[static_cast<size_t>(i)] = drives_->drive(i).position_rad();
    cell_.update(now_ns, positions_);
  }

  const hal::HalConfig& config_;
  sim::SimulatedWorld<Task> world_;
  sim::BusCell<Task> cell_;
  hal::canopen::SimulatedDriveSet* drives_ = nullptr;
  std::vector<double> positions_;
  std::vector<Vision> vision_;
  std::int64_t last_ns_ = -1;
};

int simcart(SimcartCommandOptions& o) {
  apply_world_options(o.world, o.run);
  loop::validate(o.run, loop::SettingNames::options);
  const hal::HalConfig config = hal::load_hal_config(o.cart.config_path);
  // Every DDS sensor's measurements: a vision process at --vision-rate and --vision-latency.
  sim::SensorTiming vision{{}, o.vision_rate, o.vision_latency};
  for (const auto& m : config.measurements)
    if (const hal::SensorConfig* s = config.sensor(m.sensor); s && s->kind == hal::SensorKind::dds)
      vision.measurements.push_back(m.measurement);
  if (!vision.measurements.empty()) o.run.sensor_timing.push_back(vision);
  sim::WorldSettings ws = loop::world_settings(o.run);
  ws.context = "simcart";
  return tasks::with_task(o.run.task, [&]<class Task>() {
    WorldOnBus<Task> world(config, ws, o);
    return hal::tools::run_simcart(o.cart, &world);
  });
}

}  // namespace

void add_simcart_command(CLI::App& app) {
  auto o = std::make_shared<SimcartCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simcart",
      "the simulated cart on a CAN interface: the drives and sensor nodes of a hardware configuration, the "
      "true world behind the sensors, the vision over DDS");
  hal::tools::add_simcart_options(*cmd, o->cart, kVisionCommands);
  cmd->add_option("--task", o->run.task, "compiled task whose true world the sensors read")
      ->capture_default_str();
  add_world_options(*cmd, o->run, o->world);
  add_network_options(*cmd, o->network);
  cmd->add_option("--vision-rate", o->vision_rate,
                  "frame rate of the vision process (every kind: dds sensor), Hz")
      ->transform(number(kVisionRate))
      ->capture_default_str();
  cmd->add_option("--vision-latency", o->vision_latency, "from an image's capture to its features on DDS, s")
      ->transform(number(kVisionLatency))
      ->capture_default_str();
  cmd->callback([o] {
    const int rc = simcart(*o);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace tasc::cli
