// Differential-drive wheel odometry: the cart's world pose integrated from its two wheel
// angles. With CAN only the wheel angles cross the bus, so every backend gets the cart pose
// this one way (RobotHardware::cart_pose()); the same wheel motion gives the same pose on
// `sim` and `socketcan`. Robot geometry only (wheel radius, track), no task math.
#pragma once

#include <cstdint>

namespace tasc::hal {

/// The cart frame in the world (x, y in m, heading in rad), what a localisation reports.
struct CartPose {
  double x = 0, y = 0, heading = 0;
  bool valid = false;
  std::int64_t stamp_ns = 0;
};

struct CartGeometry {
  double wheel_radius = 0.1;  // m
  double track = 0.5;         // m, distance between the wheels' contact points
};

class WheelOdometry {
 public:
  explicit WheelOdometry(const CartGeometry& g = {}) : g_(g) {}

  const CartGeometry& geometry() const { return g_; }
  /// Declares the cart to be at `pose` now, with the wheels at these angles (rad).
  void reset(double x, double y, double heading, double left, double right, std::int64_t stamp_ns);
  /// The wheels are at these angles now: integrates the motion since the last call as one
  /// arc (exact for wheel speeds constant in between; left and right turn the cart
  /// forward for positive angles, the right one faster turns it counter-clockwise).
  void update(double left, double right, std::int64_t stamp_ns);
  /// Invalid until reset().
  const CartPose& pose() const { return pose_; }

 private:
  CartGeometry g_;
  CartPose pose_;
  double left_ = 0, right_ = 0;
};

}  // namespace tasc::hal
