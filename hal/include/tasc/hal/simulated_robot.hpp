// The built-in simulated backend: a robot with ideal velocity dynamics (the study's
// "robot with ideal velocity dynamics"): every drive follows its velocity command exactly
// and integrates its position at the control rate. A differential-drive cart is its two
// wheel drives; its world pose comes from their angles by the wheel odometry every backend
// uses (RobotHardware::cart_pose(), wheel_odometry.hpp). It knows nothing about tasks.
#pragma once

#include <tasc/hal/hardware.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>

namespace tasc::hal {

struct DriveReading {
  double position = 0;  // rad
  double velocity = 0;  // rad/s
  bool valid = false;
  std::int64_t stamp_ns = 0;
};

struct SimulatedRobotConfig {
  int joints = 6;
  bool cart = false;          // two more drives: left, right wheel
  double wheel_radius = 0.1;  // m, the cart's geometry (odometry of SimBackend)
  double track = 0.5;         // m
};

class SimulatedRobot {
 public:
  explicit SimulatedRobot(const SimulatedRobotConfig& c);

  int drive_count() const { return drives_; }
  const SimulatedRobotConfig& config() const { return config_; }

  void set_joint_position(int joint, double position);

  /// Velocity commands, one per drive: joints, then left and right wheel.
  void write(std::span<const double> velocity);
  /// Advances the simulated time by dt seconds.
  void advance(double dt);

  DriveReading drive(int i) const;
  double time() const { return time_; }

 private:
  void check_drive(int i) const;
  SimulatedRobotConfig config_;
  int drives_;
  std::array<double, kMaxDrives> position_{}, velocity_{}, command_{};
  double time_ = 0;
};

}  // namespace tasc::hal
