// The built-in simulated backend: a robot with ideal velocity dynamics (the study's
// "robot with ideal velocity dynamics"): every drive follows its velocity command exactly
// and integrates its position at the control rate; a differential-drive cart integrates
// its world pose from the two wheel speeds by ordinary unicycle kinematics (exact for
// wheel speeds constant over a period). It knows nothing about tasks.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>

namespace tasc::hal {

constexpr int kMaxDrives = 16;

struct DriveReading {
  double position = 0;  // rad
  double velocity = 0;  // rad/s
  bool valid = false;
  std::int64_t stamp_ns = 0;
};

/// Pose of the cart frame in the world (a localisation system, eq. (14)).
struct CartPoseReading {
  double x = 0, y = 0, heading = 0;
  bool valid = false;
  std::int64_t stamp_ns = 0;
};

struct SimulatedRobotConfig {
  int joints = 6;
  bool cart = false;          // two more drives: left, right wheel
  double wheel_radius = 0.1;  // m
  double track = 0.5;         // m
};

class SimulatedRobot {
 public:
  explicit SimulatedRobot(const SimulatedRobotConfig& c);

  int drive_count() const { return drives_; }
  const SimulatedRobotConfig& config() const { return config_; }

  void set_joint_position(int joint, double position);
  void set_cart_pose(double x, double y, double heading);

  /// Velocity commands, one per drive: joints, then left and right wheel.
  void write(std::span<const double> velocity);
  /// Advances the simulated time by dt seconds.
  void advance(double dt);

  DriveReading drive(int i) const;
  CartPoseReading cart_pose() const;
  double time() const { return time_; }

 private:
  void check_drive(int i) const;
  SimulatedRobotConfig config_;
  int drives_;
  std::array<double, kMaxDrives> position_{}, velocity_{}, command_{};
  double x_ = 0, y_ = 0, heading_ = 0;
  double time_ = 0;
};

}  // namespace tasc::hal
