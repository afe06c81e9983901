// The simulated world behind the hardware boundary: WorldSource<Task> is a
// hal::MeasurementSource (name "world", one value per task measurement, named as the
// task names it) whose sample(now) is what SimulatedWorld<Task> measures with the robot
// where the hardware it is given (the `sim` backend) says it is: its drive positions and
// its cart pose (wheel odometry). hal includes no task math: this room implements hal's
// interface and is injected into the hardware.
//
// chi_q_from_hardware() is the one reading of chi_q from a RobotHardware: the drives are
// the non-cart coordinates in order (SimulatedWorld::free()), the cart coordinates come
// from the cart's world pose.
#pragma once

#include <tasc/differential_drive.hpp>
#include <tasc/hal/hardware.hpp>
#include <tasc/hal/measurement.hpp>
#include <tasc/sim/world.hpp>

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace tasc::sim {

template <class Task>
typename Task::VectorQ chi_q_from_hardware(const hal::RobotHardware& hw, const std::vector<int>& free) {
  typename Task::VectorQ q = Task::VectorQ::Zero();
  for (size_t k = 0; k < free.size(); ++k) q[free[k]] = hw.drive(static_cast<int>(k)).position;
  if constexpr (Task::has_differential_drive) {
    const auto c = hw.cart_pose();
    const auto r = cart_coordinates_from_world_pose(c.x, c.y, c.heading);
    q[Task::drive_x] = r[0];
    q[Task::drive_y] = r[1];
    q[Task::drive_psi] = r[2];
  }
  return q;
}

template <class Task>
class WorldSource final : public hal::MeasurementSource {
 public:
  /// `world` and `hw` outlive the source. World time is (now - t0_ns) / 1e9.
  WorldSource(SimulatedWorld<Task>& world, const hal::RobotHardware& hw, std::int64_t t0_ns = 0)
      : world_(world), hw_(hw), t0_ns_(t0_ns) {}

  std::string_view name() const override { return "world"; }
  int value_count() const override { return Task::nz; }
  std::string_view value_name(int k) const override {
    return Task::info().measurements[static_cast<size_t>(k)].name;
  }

  /// The world's readings with the robot at the hardware's positions; all invalid if the true
  /// features cannot be computed. No allocation.
  void sample(std::int64_t now_ns, std::span<hal::MeasurementReading> out) override {
    const typename Task::VectorQ q = chi_q_from_hardware<Task>(hw_, world_.free());
    const bool ok = world_.measure(q, static_cast<double>(now_ns - t0_ns_) * 1e-9, now_ns, r_);
    for (int i = 0; i < Task::nz && static_cast<size_t>(i) < out.size(); ++i) {
      const auto k = static_cast<size_t>(i);
      out[k].value = ok ? r_.z[i] : 0.0;
      out[k].valid = ok && r_.valid[k];
      out[k].stamp_ns = ok ? r_.stamp_ns[k] : now_ns;
    }
  }

 private:
  SimulatedWorld<Task>& world_;
  const hal::RobotHardware& hw_;
  std::int64_t t0_ns_;
  Readings<Task> r_;
};

}  // namespace tasc::sim
