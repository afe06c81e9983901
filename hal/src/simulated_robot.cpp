#include <tasc/hal/simulated_robot.hpp>

#include <cmath>
#include <string>

namespace tasc::hal {

SimulatedRobot::SimulatedRobot(const SimulatedRobotConfig& c)
    : config_(c), drives_(c.joints + (c.cart ? 2 : 0)) {
  if (c.joints < 0 || drives_ > kMaxDrives)
    throw std::invalid_argument("simulated robot: " + std::to_string(drives_) + " drives, at most " +
                                std::to_string(kMaxDrives));
  if (c.cart && !(c.wheel_radius > 0 && c.track > 0))
    throw std::invalid_argument("simulated robot: wheel radius and track must be > 0");
}

void SimulatedRobot::check_drive(int i) const {
  if (i < 0 || i >= drives_)
    throw std::out_of_range("simulated robot: drive " + std::to_string(i) + " of " + std::to_string(drives_));
}

void SimulatedRobot::set_joint_position(int joint, double position) {
  check_drive(joint);
  position_[static_cast<size_t>(joint)] = position;
}

void SimulatedRobot::write(std::span<const double> velocity) {
  const size_t n = std::min(velocity.size(), static_cast<size_t>(drives_));
  for (size_t i = 0; i < n; ++i)
    command_[i] = std::isfinite(velocity[i]) ? velocity[i] : 0.0;  // never integrate NaN
  for (size_t i = n; i < static_cast<size_t>(drives_); ++i) command_[i] = 0.0;
}

void SimulatedRobot::advance(double dt) {
  for (int i = 0; i < drives_; ++i) {
    velocity_[static_cast<size_t>(i)] = command_[static_cast<size_t>(i)];
    position_[static_cast<size_t>(i)] += command_[static_cast<size_t>(i)] * dt;
  }
  time_ += dt;
}

DriveReading SimulatedRobot::drive(int i) const {
  check_drive(i);
  return {position_[static_cast<size_t>(i)], velocity_[static_cast<size_t>(i)], true,
          static_cast<std::int64_t>(std::llround(time_ * 1e9))};
}

}  // namespace tasc::hal
