#include <tasc/hal/backend_factory.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/sim_backend.hpp>
#include <tasc/loop/hardware_setup.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace tasc::loop {

std::unique_ptr<hal::RobotHardware> simulated_hardware(const RobotLayout& l) {
  return std::make_unique<hal::SimBackend>(hal::SimulatedRobotConfig{
      .joints = l.joints, .cart = l.cart, .wheel_radius = l.wheel_radius, .track = l.track});
}

namespace {

std::string list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

HardwarePlan plan_hardware(const RunSettings& s, const RobotLayout& l) {
  const SourceFactory& external = s.sensor_sources;
  HardwarePlan b;
  const int na = l.joints + (l.cart ? 2 : 0);
  if (s.hal_config.empty() && !s.hal) {
    b.drive_of_actuator.resize(static_cast<size_t>(na));
    std::iota(b.drive_of_actuator.begin(), b.drive_of_actuator.end(), 0);
    b.built_in = true;
    return b;
  }
  if (s.hal) {
    b.config = *s.hal;
  } else {
    try {
      b.config = hal::load_hal_config(s.hal_config);
    } catch (const hal::ConfigError& e) {
      throw std::invalid_argument(e.what());
    }
  }
  const hal::HalConfig& c = b.config;
  const auto fail = [&](const std::string& field, const std::string& what) {
    throw std::invalid_argument(c.error_prefix(field) + what);
  };
  const auto count = [](int n, const char* what) {
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
  };
  if (c.joint_count() != l.joints || c.wheel_count() != (l.cart ? 2 : 0))
    fail("drives", count(c.joint_count(), "joint drive") + " and " + count(c.wheel_count(), "wheel drive") +
                       ", the task '" + l.task + "' needs " + count(l.joints, "joint drive") + " and " +
                       count(l.cart ? 2 : 0, "wheel drive"));
  if (l.cart) {
    const auto same = [&](double file, double task, const char* field) {
      if (std::abs(file - task) > 1e-12 * std::max(1.0, std::abs(task))) {
        std::ostringstream w;
        w << file << " m, but the task '" << l.task << "' models " << task << " m";
        fail(field, w.str());
      }
    };
    same(c.cart.wheel_radius, l.wheel_radius, "cart.wheel_radius");
    same(c.cart.track, l.track, "cart.track");
  }
  if (c.backend == hal::BackendKind::socketcan) {
    // The master sends one SYNC per cycle: the SYNC period is the control period.
    if (std::abs(c.canopen.sync_period_s * s.rate - 1.0) > 1e-9) {
      std::ostringstream w;
      w << c.canopen.sync_period_s * 1e3 << " ms (" << 1.0 / c.canopen.sync_period_s
        << " Hz) is the control period, but the run's rate is " << s.rate << " Hz (--rate)";
      fail("canopen.sync_period_ms", w.str());
    }
    if (!s.realtime)
      fail("backend", "socketcan runs on the bus's clock: it needs real-time pacing (no --fast)");
  }
  // Drives by name: every drive names a task coordinate (or a wheel), every task joint has one.
  for (const auto& d : c.drives) {
    if (d.kind != hal::DriveKind::joint) continue;
    if (std::find(l.joint_coordinates.begin(), l.joint_coordinates.end(), d.coordinate) ==
        l.joint_coordinates.end())
      fail(d.field + ".coordinate", "'" + d.coordinate + "' is not a joint coordinate of the task '" +
                                        l.task + "' (joints: " + list(l.joint_coordinates) + ")");
  }
  for (const auto& name : l.joint_coordinates) {
    const int d = c.drive_of_coordinate(name);
    if (d < 0) fail("drives", "no drive drives the task's joint '" + name + "' (coordinate: " + name + ")");
    b.drive_of_actuator.push_back(d);
  }
  if (l.cart) {
    b.drive_of_actuator.push_back(c.joint_count());      // the left wheel (the configuration's order)
    b.drive_of_actuator.push_back(c.joint_count() + 1);  // the right wheel
  }
  // Measurements by name: each bound one is the task's, each sensor measurement of the task is bound.
  for (const auto& m : c.measurements)
    if (std::find(l.measurements.begin(), l.measurements.end(), m.measurement) == l.measurements.end())
      fail("measurements." + m.measurement, "'" + m.measurement + "' is not a measurement of the task '" +
                                                l.task + "' (measurements: " + list(l.measurements) + ")");
  for (size_t i = 0; i < l.measurements.size(); ++i) {
    const auto& name = l.measurements[i];
    const bool bound = std::any_of(c.measurements.begin(), c.measurements.end(),
                                   [&](const auto& m) { return m.measurement == name; });
    if (!bound && !l.robot_measurement[i])
      fail("measurements", "the task's measurement '" + name +
                               "' is not bound to a sensor value (measurements: {" + name +
                               ": {sensor: ..., value: ...}})");
  }
  for (size_t i = 0; i < c.sensors.size(); ++i) {
    const auto& sc = c.sensors[i];
    const std::string field = "sensors[" + std::to_string(i) + "]";
    if (sc.kind == hal::SensorKind::sim) {  // also on a bus: simulated sensors, real drives
      if (!b.world_sensors.empty())         // one world, measured once per cycle (its noise, its truth)
        fail(field, "a second simulated world (kind sim) '" + sc.name + "': there is one, '" +
                        b.world_sensors.front() + "'; bind every simulated measurement to it");
      b.world_sensors.push_back(sc.name);
    } else if (sc.kind == hal::SensorKind::dds) {
      // Its capture stamps are CLOCK_MONOTONIC; the sim backend runs on simulated time, on
      // which every DDS reading would be from the far past (always invalid, never a word).
      if (c.backend != hal::BackendKind::socketcan)
        fail(field, "sensor '" + sc.name + "' (kind dds) stamps on CLOCK_MONOTONIC; backend " +
                        "sim runs on simulated time: use it with a bus backend (socketcan)");
      if (!external)
        fail(field, "sensor '" + sc.name +
                        "' (kind dds) needs the DDS measurement input, which this build of " +
                        "tasc does not have (tasc-static has no DDS)");
      b.external_sensors.push_back(i);
    }
  }
  b.bindings = c.measurement_bindings();
  return b;
}

BoundHardware open_hardware(const RunSettings& s, const RobotLayout& l) {
  HardwarePlan p = plan_hardware(s, l);
  BoundHardware b;
  b.drive_of_actuator = p.drive_of_actuator;
  b.built_in = p.built_in;
  if (p.built_in) {
    b.hw = simulated_hardware(l);
    return b;
  }
  const hal::HalConfig& c = p.config;
  b.config = s.hal_config.empty() ? c.source : s.hal_config;
  b.world_sensors = p.world_sensors;
  b.bindings = p.bindings;
  for (const auto& d : c.drives) b.drive_max_velocity.push_back(d.max_velocity);
  for (const auto& d : c.drives)
    b.drive_labels.push_back(d.name + " (" +
                             (d.kind == hal::DriveKind::joint   ? d.coordinate
                              : d.wheel == hal::WheelSide::left ? std::string("left wheel")
                                                                : std::string("right wheel")) +
                             (d.node_id > 0 ? ", node " + std::to_string(d.node_id) : std::string()) + ")");
  // The sources hal does not make: dds through `external` (sim: the loop's world).
  std::vector<std::unique_ptr<hal::MeasurementSource>> made;
  for (const std::size_t i : p.external_sensors) {
    try {
      made.push_back(s.sensor_sources(c.sensors[i]));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(c.error_prefix("sensors[" + std::to_string(i) + "]") + e.what());
    }
  }
  b.hw = hal::make_hardware(c);
  for (auto& src : made) {
    std::string error;
    if (!b.hw->add_source(std::move(src), error)) throw std::invalid_argument(c.source + ": " + error);
  }
  return b;
}

}  // namespace tasc::loop
