// The robot hardware a closed loop drives: the built-in `sim` backend for the task's robot,
// or the one a hal configuration file names (`tasc run --hal robot.yaml`), checked against
// what the task needs. Not real-time: called once before the loop starts.
#pragma once

#include <tasc/hal/hardware.hpp>

#include <memory>
#include <string>

#include "simulation.hpp"

namespace tasc::loop {

/// What the task's robot is made of (from the compiled task).
struct RobotLayout {
  std::string task;
  int joints = 0;
  bool cart = false;  // a differential-drive cart: two wheel drives after the joints
  double wheel_radius = 0, track = 0;
};

/// The built-in simulated robot of the layout (the default of `tasc run`).
std::unique_ptr<hal::RobotHardware> simulated_hardware(const RobotLayout& layout);

/// settings.hal_config empty: simulated_hardware(layout). Otherwise the backend the file
/// names; throws std::invalid_argument "file:line:1: error: field 'f': ..." when the file
/// is wrong or does not fit the task (joint and wheel drives, cart geometry, SYNC period
/// versus settings.rate, socketcan without real-time pacing), and the bus's error when it
/// cannot be opened.
std::unique_ptr<hal::RobotHardware> open_hardware(const RunSettings& settings, const RobotLayout& layout);

}  // namespace tasc::loop
