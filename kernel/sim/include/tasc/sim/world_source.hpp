// The simulated world behind the hardware boundary: WorldSource<Task> is a
// hal::MeasurementSource (name "world", one value per task measurement, named as the
// task names it) whose sample(now) is what SimulatedWorld<Task> measures with the robot
// where the hardware it is given (the `sim` backend) says it is: its drive positions and
// its cart pose (wheel odometry). hal includes no task math: this room implements hal's
// interface and is injected into the hardware.
//
// chi_q_from_hardware() is the one reading of chi_q from a RobotHardware: the drives are
// the non-cart coordinates (SimulatedWorld::free()), in order or through `drive_of` (the
// drive of each actuator, bound by name: loop::BoundHardware), the cart coordinates come
// from the cart's world pose.
#pragma once

#include <tasc/differential_drive.hpp>
#include <tasc/hal/hardware.hpp>
#include <tasc/hal/measurement.hpp>
#include <tasc/sim/world.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tasc::sim {

template <class Task>
typename Task::VectorQ chi_q_from_hardware(const hal::RobotHardware& hw, const std::vector<int>& free,
                                           const std::vector<int>* drive_of = nullptr) {
  typename Task::VectorQ q = Task::VectorQ::Zero();
  for (size_t k = 0; k < free.size(); ++k)
    q[free[k]] = hw.drive(drive_of ? (*drive_of)[k] : static_cast<int>(k)).position;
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
  /// `world`, `hw` and `drive_of` (if given: the drive of each actuator) outlive the source.
  /// `name`: the sensor's name in the configuration. World time is (now - t0_ns) / 1e9.
  WorldSource(SimulatedWorld<Task>& world, const hal::RobotHardware& hw, std::string name = "world",
              const std::vector<int>* drive_of = nullptr, std::int64_t t0_ns = 0)
      : world_(world), hw_(hw), name_(std::move(name)), drive_of_(drive_of), t0_ns_(t0_ns) {}

  std::string_view name() const override { return name_; }
  /// The last sample() could compute the true features (else every reading was invalid).
  bool last_ok() const { return ok_; }
  /// Until armed, sample() reads nothing from the world (every value invalid, the world's
  /// noise, frames and warm start untouched): the hardware's reads of the bring-up (drives at
  /// their power-on positions, the start move) do not count as the world's measurements.
  /// Armed from construction unless `armed` = false. t0_ns: the hardware time of world time 0
  /// (a bus's CLOCK_MONOTONIC at the loop's start; the sim backend's is 0).
  void arm(bool armed = true) { armed_ = armed; }
  void arm(std::int64_t t0_ns) { armed_ = true, t0_ns_ = t0_ns; }
  int value_count() const override { return Task::nz; }
  std::string_view value_name(int k) const override {
    return Task::info().measurements[static_cast<size_t>(k)].name;
  }

  /// The world's readings with the robot at the hardware's positions; all invalid if the true
  /// features cannot be computed. No allocation.
  void sample(std::int64_t now_ns, std::span<hal::MeasurementReading> out) override {
    if (!armed_) {
      for (auto& o : out) o = hal::MeasurementReading{0.0, now_ns, false};
      ok_ = true;
      return;
    }
    const typename Task::VectorQ q = chi_q_from_hardware<Task>(hw_, world_.free(), drive_of_);
    const bool ok = ok_ = world_.measure(q, static_cast<double>(now_ns - t0_ns_) * 1e-9, now_ns, r_);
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
  std::string name_;
  const std::vector<int>* drive_of_;
  std::int64_t t0_ns_;
  bool ok_ = true;
  bool armed_ = true;
  Readings<Task> r_;
};

}  // namespace tasc::sim
