// BusCell<Task>: the simulated world behind a hardware configuration's bus (`tasc simcart`):
// what the cell's sensors read with the robot where the bus's drives are. The drives are bound
// to the task's coordinates by name as the kernel binds them (`coordinate: arm.q3`, `wheel:
// left`), the sensor values to the task's measurements by the configuration's `measurements:`
// section. The true chi_q: the joints are the joint drives' positions, the cart pose is wheel
// odometry (hal::WheelOdometry, the kernel's own) from the world's start pose with the wheels
// where they are at the first update (the kernel starts its odometry at the same start pose
// and does not turn the wheels before). World time is CLOCK_MONOTONIC since the first update.
//
// The world is the one SimulatedWorld (same settings as the kernel's run: the same true chi_u,
// teaching, start, noise and sensor timing). Not real-time (a simulator process).
#pragma once

#include <tasc/differential_drive.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/wheel_odometry.hpp>
#include <tasc/names.hpp>
#include <tasc/sim/world.hpp>

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace tasc::sim {

template <class Task>
class BusCell {
 public:
  using VectorQ = typename Task::VectorQ;
  static constexpr int nq = Task::nq, nz = Task::nz;

  /// One reading of a sensor value: SI value, validity and capture stamp (CLOCK_MONOTONIC ns).
  struct Value {
    double value = 0;
    bool valid = false;
    std::int64_t stamp_ns = 0;
  };

  /// Binds `config` to the task; throws std::invalid_argument "file:line:1: error: field ...: ..."
  /// for a drive whose coordinate the task does not have, a task joint no drive drives, a
  /// missing wheel, or a measurement the task does not have.
  BusCell(SimulatedWorld<Task>& world, const hal::HalConfig& config)
      : world_(world), config_(config), odometry_(config.cart) {
    const auto& info = Task::info();
    coordinate_of_drive_.assign(config.drives.size(), -1);
    for (size_t d = 0; d < config.drives.size(); ++d) {
      const hal::DriveConfig& dc = config.drives[d];
      if (dc.kind == hal::DriveKind::wheel) {
        (dc.wheel == hal::WheelSide::left ? left_ : right_) = static_cast<int>(d);
        continue;
      }
      const int j = names::index_of(info.robot, dc.coordinate);
      if (j < 0)
        throw std::invalid_argument(config.error_prefix(dc.field + ".coordinate") +
                                    names::no_such(info.name, "robot coordinate", dc.coordinate));
      coordinate_of_drive_[d] = j;
    }
    for (const int j : world.free())
      if (config.drive_of_coordinate(info.robot[static_cast<size_t>(j)].name) < 0)
        throw std::invalid_argument(config.error_prefix("drives") +
                                    "no drive drives the task's coordinate '" +
                                    info.robot[static_cast<size_t>(j)].name + "'");
    if (Task::has_differential_drive && (left_ < 0 || right_ < 0))
      throw std::invalid_argument(config.error_prefix("drives") +
                                  "the cart needs a left and a right wheel drive");
    for (const auto& m : config.measurements) {
      const int i = names::index_of(info.measurements, m.measurement);
      if (i < 0)
        throw std::invalid_argument(config.error_prefix("measurements." + m.measurement) +
                                    names::no_such(info.name, "measurement", m.measurement));
      bound_.push_back({m.sensor, m.value, i});
    }
    q_ = world.start();
  }

  /// The measurement bound to `sensor`'s value `value`, or -1 (not bound: the sensor sends 0).
  int measurement_of(const std::string& sensor, const std::string& value) const {
    for (const auto& b : bound_)
      if (b.sensor == sensor && b.value == value) return b.measurement;
    return -1;
  }

  /// The drives' output positions now (rad, in the configuration's order): the true chi_q,
  /// then what the sensors read. False if the world could not compute its features (a
  /// degenerate pose): every reading is invalid then.
  bool update(std::int64_t now_ns, std::span<const double> drive_positions) {
    for (size_t d = 0; d < coordinate_of_drive_.size() && d < drive_positions.size(); ++d)
      if (coordinate_of_drive_[d] >= 0) q_[coordinate_of_drive_[d]] = drive_positions[d];
    if constexpr (Task::has_differential_drive) {
      const double l = drive_positions[static_cast<size_t>(left_)],
                   r = drive_positions[static_cast<size_t>(right_)];
      if (!started_) {
        const VectorQ& s = world_.start();
        const auto wp =
            world_pose_from_cart_coordinates(s[Task::drive_x], s[Task::drive_y], s[Task::drive_psi]);
        odometry_.reset(wp[0], wp[1], wp[2], l, r, now_ns);
      } else {
        odometry_.update(l, r, now_ns);
      }
      const hal::CartPose& p = odometry_.pose();
      const auto c = cart_coordinates_from_world_pose(p.x, p.y, p.heading);
      q_[Task::drive_x] = c[0];
      q_[Task::drive_y] = c[1];
      q_[Task::drive_psi] = c[2];
    }
    if (!started_) t0_ns_ = now_ns, started_ = true;
    ok_ = world_.measure(q_, static_cast<double>(now_ns - t0_ns_) * 1e-9, now_ns, r_);
    return ok_;
  }

  /// Measurement i as the sensors read it at the last update.
  Value reading(int i) const {
    const auto k = static_cast<size_t>(i);
    if (!ok_ || i < 0 || i >= nz) return {0.0, false, r_.stamp_ns[0]};
    return {r_.z[i], r_.valid[k], r_.stamp_ns[k]};
  }
  /// The true chi_q at the last update.
  const VectorQ& q() const { return q_; }
  SimulatedWorld<Task>& world() { return world_; }

 private:
  struct Bound {
    std::string sensor, value;
    int measurement;
  };
  SimulatedWorld<Task>& world_;
  const hal::HalConfig& config_;
  hal::WheelOdometry odometry_;
  std::vector<int> coordinate_of_drive_;
  int left_ = -1, right_ = -1;
  std::vector<Bound> bound_;
  VectorQ q_;
  Readings<Task> r_;
  bool started_ = false, ok_ = false;
  std::int64_t t0_ns_ = 0;
};

}  // namespace tasc::sim
