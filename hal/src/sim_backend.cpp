#include <tasc/hal/sim_backend.hpp>

#include <cmath>

namespace tasc::hal {

SimulatedRobotConfig simulated_robot_config(const HalConfig& c) {
  SimulatedRobotConfig r;
  r.joints = c.joint_count();
  r.cart = c.wheel_count() == 2;
  r.wheel_radius = c.sim.wheel_radius;
  r.track = c.sim.track;
  return r;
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

CartPose SimBackend::cart_pose() const {
  const CartPoseReading r = robot_.cart_pose();
  return {r.x, r.y, r.heading, r.valid, r.stamp_ns};
}

}  // namespace tasc::hal
