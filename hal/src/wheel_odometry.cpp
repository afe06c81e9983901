#include <tasc/hal/wheel_odometry.hpp>

#include <cmath>

namespace tasc::hal {

void WheelOdometry::reset(double x, double y, double heading, double left, double right,
                          std::int64_t stamp_ns) {
  pose_ = {x, y, heading, true, stamp_ns};
  left_ = left;
  right_ = right;
}

void WheelOdometry::update(double left, double right, std::int64_t stamp_ns) {
  if (!pose_.valid) return;
  const double dl = left - left_, dr = right - right_;
  left_ = left;
  right_ = right;
  const double ds = g_.wheel_radius * (dl + dr) / 2.0;         // path length of the cart origin
  const double dpsi = g_.wheel_radius * (dr - dl) / g_.track;  // heading change
  const double h = pose_.heading;
  if (std::abs(dpsi) < 1e-9) {
    pose_.x += ds * std::cos(h);
    pose_.y += ds * std::sin(h);
  } else {  // the exact arc of radius ds / dpsi
    pose_.x += ds / dpsi * (std::sin(h + dpsi) - std::sin(h));
    pose_.y -= ds / dpsi * (std::cos(h + dpsi) - std::cos(h));
  }
  pose_.heading = h + dpsi;
  pose_.stamp_ns = stamp_ns;
}

}  // namespace tasc::hal
