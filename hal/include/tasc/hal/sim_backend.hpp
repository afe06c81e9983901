// The `sim` backend: the built-in SimulatedRobot behind the RobotHardware interface.
// read(now) advances the simulation to now; write() sets the velocity commands. Measurements
// that need task math (force/torque, camera, laser: the simulated world, written outside hal)
// come from sources injected with add_source() like on any backend; the cart pose is the
// wheel odometry of every backend.
#pragma once

#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/hardware.hpp>
#include <tasc/hal/simulated_robot.hpp>

namespace tasc::hal {

/// The SimulatedRobot a configuration describes (its joints and, with two wheels, a cart).
SimulatedRobotConfig simulated_robot_config(const HalConfig& c);

class SimBackend : public RobotHardware {
 public:
  explicit SimBackend(const SimulatedRobotConfig& c);
  explicit SimBackend(const HalConfig& c) : SimBackend(simulated_robot_config(c)) {}

  SimulatedRobot& robot() { return robot_; }
  int drive_count() const override { return robot_.drive_count(); }
  DriveFeedback drive(int i) const override;
  /// A simulation starts anywhere: sets the drive positions (joints, then wheels).
  bool set_initial_positions(std::span<const double> position) override;

 protected:
  bool on_configure() override { return true; }
  bool on_activate() override;
  bool on_deactivate() override;
  bool on_recover() override { return true; }
  bool on_read(std::int64_t now_ns) override;
  bool on_write(std::int64_t now_ns, std::span<const double> velocity) override;

 private:
  SimulatedRobot robot_;
  std::int64_t last_ns_ = -1;
  bool enabled_ = false;
};

}  // namespace tasc::hal
