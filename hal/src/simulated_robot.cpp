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

void SimulatedRobot::set_cart_pose(double x, double y, double heading) {
  x_ = x;
  y_ = y;
  heading_ = heading;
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
  if (config_.cart) {
    const double ql = command_[static_cast<size_t>(config_.joints)];
    const double qr = command_[static_cast<size_t>(config_.joints + 1)];
    const double v = config_.wheel_radius * (ql + qr) / 2.0;
    const double w = config_.wheel_radius * (qr - ql) / config_.track;
    if (std::abs(w * dt) < 1e-9) {
      x_ += v * std::cos(heading_) * dt;
      y_ += v * std::sin(heading_) * dt;
    } else {  // exact arc
      x_ += v / w * (std::sin(heading_ + w * dt) - std::sin(heading_));
      y_ -= v / w * (std::cos(heading_ + w * dt) - std::cos(heading_));
    }
    heading_ += w * dt;
  }
  time_ += dt;
}

DriveReading SimulatedRobot::drive(int i) const {
  check_drive(i);
  return {position_[static_cast<size_t>(i)], velocity_[static_cast<size_t>(i)], true,
          static_cast<std::int64_t>(std::llround(time_ * 1e9))};
}

CartPoseReading SimulatedRobot::cart_pose() const {
  return {x_, y_, heading_, config_.cart, static_cast<std::int64_t>(std::llround(time_ * 1e9))};
}

}  // namespace tasc::hal
