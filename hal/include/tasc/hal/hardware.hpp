// The hardware boundary: what a control loop sees of a robot. Drives take velocity
// commands and report position, velocity, state and fault; sensors (force/torque,
// camera features, laser range, cart pose) report readings. Every reading carries its
// validity and a timestamp. No bus, no task math.
//
// Lifecycle (like ros2_control's hardware components):
//
//   unconfigured --configure()--> inactive --activate()--> active --deactivate()--> inactive
//        any transition or read()/write() failure --> error --recover()--> unconfigured
//
// configure() opens and configures the hardware (not real-time); activate() enables the
// drives; read()/write() are the real-time cycle (no allocation, no lock, no blocking)
// and are legal only while active; a fault detected in read()/write() moves to error with
// every drive commanded to zero velocity / quick stop. The way out of error is explicit:
// recover() (fault reset, supervision re-armed) returns to unconfigured, then configure()
// and activate() again. Nothing leaves error on its own.
#pragma once

#include <tasc/hal/wheel_odometry.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <span>
#include <string>

namespace tasc::hal {

constexpr int kMaxDrives = 16;

enum class LifecycleState : std::uint8_t { unconfigured, inactive, active, error };
const char* to_string(LifecycleState s);

enum class DriveState : std::uint8_t { disabled, enabling, enabled, stopping, fault };
const char* to_string(DriveState s);

struct DriveFeedback {
  double position = 0;  // rad at the output
  double velocity = 0;  // rad/s
  DriveState state = DriveState::disabled;
  std::uint32_t fault_code = 0;  // the drive's error code (EMCY) when state is fault
  bool valid = false;
  std::int64_t stamp_ns = 0;
};

struct ForceTorqueReading {
  std::array<double, 6> wrench{};  // force (N), torque (N m) in the sensor frame
  bool valid = false;
  std::int64_t stamp_ns = 0;
};

struct CameraFeatureReading {
  static constexpr int kMaxFeatures = 8;
  std::array<double, 2 * kMaxFeatures> uv{};  // image coordinates, (u, v) per feature
  int count = 0;
  bool valid = false;
  std::int64_t stamp_ns = 0;
};

struct LaserRangeReading {
  double range = 0;  // m
  bool valid = false;
  std::int64_t stamp_ns = 0;
};

/// What went wrong, for the log and the operator (not for the real-time path to format).
struct HardwareFault {
  bool active = false;
  int drive = -1;  // index into the drives, -1 for the bus or the backend
  std::uint32_t code = 0;
  std::array<char, 192> message{};  // fixed size: set in the real-time path without allocating
  std::string text() const { return message.data(); }
};

class RobotHardware {
 public:
  virtual ~RobotHardware() = default;

  // ----- lifecycle (not real-time); false and error state on failure -----
  bool configure();
  bool activate();
  bool deactivate();
  /// The only way out of error: back to unconfigured.
  bool recover();
  /// Stops every drive and leaves the bus in the state the configuration names (not
  /// real-time), from any state: active -> inactive (deactivate()); error stays error
  /// (recover() is still the way out); inactive and a half-configured error state get what
  /// their backend needs (CANopen: the NMT command). For CANopen: quick stop until every
  /// drive has stopped, disable voltage, heartbeat consumers off, canopen.on_exit_nmt, with
  /// SYNC and heartbeat going on the cycle's schedule meanwhile. Every exit path of a
  /// program that ran the drives calls it (the CANopen backend's destructor does too).
  /// True if the backend completed its stop sequence.
  bool safe_stop();
  LifecycleState state() const { return state_; }
  const HardwareFault& fault() const { return fault_; }

  // ----- the real-time cycle: read, compute, write (legal only while active) -----
  /// Takes in the feedback up to now; false (and error state) on a detected fault.
  bool read(std::int64_t now_ns);
  /// Velocity commands in rad/s, one per drive (joints, then wheels). A non-finite
  /// command never reaches a drive: it is replaced by zero and is a fault.
  bool write(std::int64_t now_ns, std::span<const double> velocity);

  virtual int drive_count() const = 0;
  virtual DriveFeedback drive(int i) const = 0;
  virtual ForceTorqueReading force_torque() const { return {}; }
  virtual CameraFeatureReading camera_features() const { return {}; }
  virtual LaserRangeReading laser_range() const { return {}; }
  /// The cart's world pose by wheel odometry from the two wheel drives (the last two),
  /// updated in every read(); the origin at the first valid wheel readings unless
  /// set_cart_pose() says otherwise; invalid without a cart.
  CartPose cart_pose() const { return odometry_.pose(); }
  bool has_cart() const { return has_cart_; }
  const CartGeometry& cart_geometry() const { return odometry_.geometry(); }
  /// Declares the cart to be at this world pose with its wheels where they are now (not
  /// real-time; the wheel drives' positions must be valid). False without a cart.
  bool set_cart_pose(double x, double y, double heading, std::int64_t now_ns);

  /// Puts the drives at these positions (rad), as the initial condition of a simulation.
  /// Real hardware cannot be put anywhere and returns false: move it there (move_drives_to).
  virtual bool set_initial_positions(std::span<const double> /*position*/) { return false; }
  /// True if read()/write() need the CLOCK_MONOTONIC time (a real bus: timeouts, SYNC);
  /// false if any consistent time base will do (a simulation advances by the differences).
  virtual bool needs_monotonic_time() const { return false; }

  // ----- the stop request, from any thread -----
  /// Asks for zero velocity / quick stop on every drive at the next possible moment: the
  /// cycle thread honours it at the start of its next read() or write() (the hardware goes
  /// to error, "stop requested", and from then on write() sends only zero / quick stop
  /// until recover()). Lock-free and noexcept: the watchdog thread calls it while the
  /// cycle thread may hang in read() or write(). (If the cycle thread never comes back,
  /// real drives stop on their own: CANopen drives watch the master's heartbeat, 0x1016.)
  void request_stop() noexcept { stop_request_.store(true, std::memory_order_release); }
  bool stop_requested() const noexcept { return stop_request_.load(std::memory_order_acquire); }

 protected:
  // Backends implement these; a false return moves to error with fault_ set.
  virtual bool on_configure() = 0;
  virtual bool on_activate() = 0;
  virtual bool on_deactivate() = 0;
  virtual bool on_recover() = 0;
  virtual bool on_read(std::int64_t now_ns) = 0;
  virtual bool on_write(std::int64_t now_ns, std::span<const double> velocity) = 0;
  /// The stop request reached the cycle thread (state is error already): put the drives
  /// to zero / quick stop on the next write (the default: on_write() in error does that).
  virtual void on_stop_request(std::int64_t /*now_ns*/) {}
  /// safe_stop() outside active (active: on_deactivate()); the default has nothing to do.
  virtual bool on_safe_stop() { return true; }
  void set_fault(int drive, std::uint32_t code, const char* message);  // copies, no allocation
  /// Backends with two wheel drives (the last two) call this in their constructor.
  void set_cart(const CartGeometry& g);
  HardwareFault fault_;

 private:
  bool transition(bool ok, LifecycleState next);
  bool honour_stop_request(std::int64_t now_ns);
  WheelOdometry odometry_;
  bool has_cart_ = false;
  std::atomic<bool> stop_request_{false};
  static_assert(std::atomic<bool>::is_always_lock_free);
  LifecycleState state_ = LifecycleState::unconfigured;
};

/// Time for the non-real-time lifecycle waits: the real clock, or a simulated one.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() = 0;
  virtual void sleep_ns(std::int64_t ns) = 0;
  /// Sleeps until an absolute time of now_ns()'s clock.
  virtual void sleep_until_ns(std::int64_t t_ns) {
    const std::int64_t n = now_ns();
    if (t_ns > n) sleep_ns(t_ns - n);
  }
};
/// CLOCK_MONOTONIC and clock_nanosleep.
class MonotonicClock : public Clock {
 public:
  std::int64_t now_ns() override;
  void sleep_ns(std::int64_t ns) override;
  void sleep_until_ns(std::int64_t t_ns) override;
};

/// The next cycle start on the schedule `next`, `next + period`, ...: `next` if it is still
/// ahead of `now`, else the first slot after `now` (as PeriodicRunner's skip policy): a
/// starved thread skips the periods it missed instead of catching up with back-to-back
/// cycles (a burst of SYNCs the drives cannot answer in time).
inline std::int64_t skip_missed_periods(std::int64_t next, std::int64_t now, std::int64_t period) {
  if (next <= now) next += ((now - next) / period + 1) * period;
  return next;
}

/// A joint-space positioning move (not real-time): every drive at a proportional velocity
/// towards its target, clamped to its limit, one cycle per period on an absolute schedule,
/// until all are within the tolerance (then zero is written once). What a robot does to
/// reach the start pose. Every failure (a fault in read() or write(), no valid positions,
/// the timeout) still writes zero in that cycle -- quick stop to every drive once the
/// hardware is in error -- before it returns; the caller then runs safe_stop().
struct MoveSettings {
  std::int64_t period_ns = 10'000'000;
  double gain = 4.0;        // 1/s
  double tolerance = 1e-4;  // rad
  double timeout_s = 30;
  std::array<double, kMaxDrives> max_velocity{};  // rad/s per drive
};
/// False with `error` set on a hardware fault, an invalid reading or the timeout.
/// last_write_ns (optional): the clock time of the move's last write(), for the caller to
/// continue the cycle's schedule from it.
bool move_drives_to(RobotHardware& hw, Clock& clock, std::span<const double> target, const MoveSettings& m,
                    std::string& error, std::int64_t* last_write_ns = nullptr);

}  // namespace tasc::hal
