#include <tasc/hal/sim_backend.hpp>

#include <algorithm>
#include <cmath>

namespace tasc::hal {

SimulatedRobotConfig simulated_robot_config(const HalConfig& c) {
  SimulatedRobotConfig r;
  r.joints = c.joint_count();
  r.cart = c.wheel_count() == 2;
  r.wheel_radius = c.cart.wheel_radius;
  r.track = c.cart.track;
  return r;
}

SimBackend::SimBackend(const SimulatedRobotConfig& c) : robot_(c) {
  if (c.cart) set_cart({c.wheel_radius, c.track});
}

bool SimBackend::set_initial_positions(std::span<const double> position) {
  const int n = std::min(static_cast<int>(position.size()), robot_.drive_count());
  for (int i = 0; i < n; ++i) robot_.set_joint_position(i, position[static_cast<std::size_t>(i)]);
  return true;
}

bool SimBackend::on_activate() {
  enabled_ = true;
  last_ns_ = -1;
  return true;
}

bool SimBackend::on_deactivate() {
  const std::array<double, kMaxDrives> zero{};
  robot_.write(std::span<const double>(zero.data(), static_cast<std::size_t>(robot_.drive_count())));
  enabled_ = false;
  return true;
}

bool SimBackend::on_read(std::int64_t now_ns) {
  if (last_ns_ >= 0 && now_ns > last_ns_) robot_.advance(static_cast<double>(now_ns - last_ns_) * 1e-9);
  last_ns_ = now_ns;
  return true;
}

bool SimBackend::on_write(std::int64_t /*now_ns*/, std::span<const double> velocity) {
  bool finite = true;
  for (double v : velocity) finite = finite && std::isfinite(v);
  if (!finite || state() == LifecycleState::error) {
    const std::array<double, kMaxDrives> zero{};
    robot_.write(std::span<const double>(zero.data(), static_cast<std::size_t>(robot_.drive_count())));
    if (!finite) set_fault(-1, 0, "non-finite velocity command (replaced by zero)");
    return finite && state() != LifecycleState::error;
  }
  robot_.write(velocity);
  return true;
}

DriveFeedback SimBackend::drive(int i) const {
  const DriveReading r = robot_.drive(i);
  DriveFeedback f;
  f.position = r.position;
  f.velocity = r.velocity;
  f.valid = r.valid;
  f.stamp_ns = r.stamp_ns;
  f.state = state() == LifecycleState::error                ? DriveState::fault
            : enabled_ && state() == LifecycleState::active ? DriveState::enabled
                                                            : DriveState::disabled;
  return f;
}

}  // namespace tasc::hal
