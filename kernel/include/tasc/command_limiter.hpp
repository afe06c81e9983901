// The last stage before the drives: velocity limits by uniform scaling (the direction of
// motion is kept), acceleration limits (the change of command is scaled uniformly too),
// and the guard that no non-finite value ever reaches a drive.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace tasc {

struct LimitInfo {
  bool finite = true;           // false: the command was replaced by zero
  double velocity_scale = 1.0;  // < 1: velocity limits were active
  double acceleration_scale = 1.0;
};

template <int N>
class CommandLimiter {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  CommandLimiter() {
    max_velocity_.setConstant(1.0);
    max_acceleration_.setConstant(10.0);
    last_.setZero();
  }
  void set_limits(const Vector& max_velocity, const Vector& max_acceleration) {
    max_velocity_ = max_velocity;
    max_acceleration_ = max_acceleration;
  }
  const Vector& max_velocity() const { return max_velocity_; }
  const Vector& max_acceleration() const { return max_acceleration_; }
  /// The command actually sent last (after limiting).
  const Vector& last() const { return last_; }
  void reset(const Vector& current = Vector::Zero()) { last_ = current; }

  /// Limits `cmd` in place. A non-finite entry anywhere makes the whole command zero.
  LimitInfo apply(Vector& cmd, double dt) {
    LimitInfo info;
    if (!std::isfinite(cmd.sum()) || !std::isfinite(dt) || !(dt > 0)) {
      cmd.setZero();
      last_.setZero();
      info.finite = false;
      return info;
    }
    for (int i = 0; i < N; ++i) {
      const double m = std::abs(cmd[i]);
      if (m > max_velocity_[i]) info.velocity_scale = std::min(info.velocity_scale, max_velocity_[i] / m);
    }
    cmd *= info.velocity_scale;
    delta_ = cmd - last_;
    for (int i = 0; i < N; ++i) {
      const double m = std::abs(delta_[i]);
      const double allowed = max_acceleration_[i] * dt;
      if (m > allowed) info.acceleration_scale = std::min(info.acceleration_scale, allowed / m);
    }
    cmd = last_ + info.acceleration_scale * delta_;
    last_ = cmd;
    return info;
  }

 private:
  Vector max_velocity_, max_acceleration_, last_, delta_;
};

}  // namespace tasc
