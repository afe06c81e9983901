// Reference generator (Fig. 6): per output a target y_target (constant, taught, or set at run
// time) and a smooth reference trajectory y_d(t), ydot_d(t) towards it that respects the
// reference constraints |ydot_d| <= v_max, |yddot_d| <= a_max (the seed's "reference
// constraints"). With unbounded limits the reference steps to the target.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace tasc {

template <int N>
class ReferenceGenerator {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  ReferenceGenerator() {
    target_.setZero();
    y_.setZero();
    v_.setZero();
    max_rate_.setConstant(std::numeric_limits<double>::infinity());
    max_accel_.setConstant(std::numeric_limits<double>::infinity());
  }
  /// Starts the trajectory at y0 with zero rate.
  void reset(const Vector& y0) {
    y_ = y0;
    v_.setZero();
  }
  void set_target(const Vector& t) { target_ = t; }
  void set_target(int i, double t) { target_[i] = t; }
  void set_limits(const Vector& max_rate, const Vector& max_accel) {
    max_rate_ = max_rate;
    max_accel_ = max_accel;
  }
  const Vector& target() const { return target_; }
  const Vector& position() const { return y_; }  // y_d
  const Vector& rate() const { return v_; }      // ydot_d

  /// Advances by dt: the rate heads for the largest value from which the target can still be
  /// reached with the acceleration bound, limited by max_rate.
  void advance(double dt) {
    for (int i = 0; i < N; ++i) {
      const double e = target_[i] - y_[i];
      if (!std::isfinite(max_rate_[i]) && !std::isfinite(max_accel_[i])) {
        y_[i] = target_[i];
        v_[i] = 0;
        continue;
      }
      // The fastest rate from which the target can still be reached with steps of at most
      // a dt of deceleration per period (the discrete form of sqrt(2 a |e|)).
      const double adt = max_accel_[i] * dt;
      const double stoppable =
          std::isfinite(adt) ? adt * (std::sqrt(0.25 + 2.0 * std::abs(e) / (adt * dt)) - 0.5) : INFINITY;
      const double v_wanted = std::copysign(std::min({max_rate_[i], stoppable, std::abs(e) / dt}), e);
      const double dv = std::clamp(v_wanted - v_[i], -max_accel_[i] * dt, max_accel_[i] * dt);
      v_[i] += dv;
      v_[i] = std::clamp(v_[i], -max_rate_[i], max_rate_[i]);
      y_[i] += v_[i] * dt;
      if ((target_[i] - y_[i]) * e <= 0) {  // passed or reached it
        y_[i] = target_[i];
        v_[i] = 0;
      }
    }
  }

 private:
  Vector target_, y_, v_, max_rate_, max_accel_;
};

}  // namespace tasc
