// The robot hardware a closed loop drives and how the task is bound to it: the built-in
// `sim` backend for the task's robot, or the one a hal configuration file names
// (`tasc run --hal robot.yaml`), checked against what the task needs. Drives are bound to
// the task's coordinates by name (`coordinate: arm.q3`, `wheel: left`), measurements to
// sensor values by name (`measurements:`), never by order. Not real-time: called once
// before the loop starts.
#pragma once

#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/hardware.hpp>
#include <tasc/hal/measurement.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "simulation.hpp"

namespace tasc::loop {

/// What the task's robot is made of and what it measures (from the compiled task).
struct RobotLayout {
  std::string task;
  int joints = 0;
  bool cart = false;  // a differential-drive cart: two wheel drives after the joints
  double wheel_radius = 0, track = 0;
  std::vector<std::string> joint_coordinates;  // the non-cart robot coordinates, in actuator order
  std::vector<std::string> measurements;       // the task's measurement names
  std::vector<bool> robot_measurement;         // a robot coordinate (the cart pose): from chi_q unless bound
};

/// The hardware of a run and how the task is bound to it.
struct BoundHardware {
  std::unique_ptr<hal::RobotHardware> hw;
  /// Actuator j (the task's joints in order, then the left and the right wheel) -> drive index.
  std::vector<int> drive_of_actuator;
  /// The configuration's `kind: sim` sensors: the loop's simulated world provides each.
  std::vector<std::string> world_sensors;
  /// The measurements section, bound once every source is added (RobotHardware::bind_measurements).
  std::vector<hal::MeasurementBinding> bindings;
  /// No configuration: the built-in sim backend, every measurement from the world.
  bool built_in = false;
  std::string config;  // the file
  /// By drive: "joint3 (arm.q3, node 3)", for the start move's plan; empty: "drive <i>".
  std::vector<std::string> drive_labels;
  /// By drive: its max_velocity in the configuration, rad/s (the drive clamps its command to
  /// it); empty: none (the built-in simulation).
  std::vector<double> drive_max_velocity;
};

/// What open_hardware() checks before it opens anything: the configuration and how the task
/// binds to it (`tasc config check` stops here: no bus is opened, no DDS reader created).
struct HardwarePlan {
  bool built_in = false;  // no configuration: the built-in sim backend, every measurement from the world
  hal::HalConfig config;  // the configuration (not built_in)
  std::vector<int> drive_of_actuator;
  std::vector<std::string> world_sensors;
  std::vector<hal::MeasurementBinding> bindings;
  std::vector<std::size_t> external_sensors;  // config.sensors made by settings.sensor_sources (kind dds)
};

/// The built-in simulated robot of the layout (the default of `tasc run`).
std::unique_ptr<hal::RobotHardware> simulated_hardware(const RobotLayout& layout);

/// settings.hal_config empty and no settings.hal: simulated_hardware(layout), built_in. Otherwise the backend
/// the file names, with its CANopen sensor nodes and (through `external`) its DDS inputs
/// added (settings.sensor_sources); throws std::invalid_argument "file:line:1: error: field 'f': ..." when
/// the file is wrong or does not fit the task (a drive for a coordinate the task does not have, a task joint
/// no drive drives, a wheel missing, the cart geometry, a measurement the task does not have, a sensor
/// measurement of the task that is not bound, the SYNC period versus settings.rate, socketcan without
/// real-time pacing, a dds sensor without settings.sensor_sources), and the bus's error when it cannot be
/// opened.
BoundHardware open_hardware(const RunSettings& settings, const RobotLayout& layout);
/// open_hardware()'s checks, throwing the same errors, without opening the bus or making a
/// source: settings.hal (parsed already) or else the file settings.hal_config.
HardwarePlan plan_hardware(const RunSettings& settings, const RobotLayout& layout);

}  // namespace tasc::loop
