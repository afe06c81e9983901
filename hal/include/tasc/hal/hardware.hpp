// The hardware boundary: what a control loop sees of a robot. Drives take velocity
// commands and report position, velocity, state and fault; measurement sources
// (measurement.hpp: CANopen sensor nodes, DDS inputs, the simulated world) report named
// values, bound to the task's measurements by name (bind_measurements()). Every reading
// carries its validity and capture timestamp; a bound reading older than its maximum age
// is invalid. No bus, no task math.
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

#include <tasc/hal/measurement.hpp>
#include <tasc/hal/wheel_odometry.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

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

/// The binding of one task measurement to one value of a source (a hal configuration's
/// `measurements:` entry; HalConfig::measurement_bindings() makes them).
struct MeasurementBinding {
  std::string measurement;      // the task's name, "a.force_z"
  std::string sensor;           // the source's name(), "ft"
  std::string value;            // the source's value_name(k), "fz"
  std::int64_t max_age_ns = 0;  // a reading older than this is invalid; 0: no limit
  std::string where;            // "file:line:col" of the entry, the start of its errors
  std::string field;            // "measurements.a.force_z"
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

  // ----- measurements (sources and their binding: not real-time, while unconfigured) -----
  /// Adds a source the hardware samples in every read() (after the drives) and starts and
  /// stops with activate() / deactivate() / safe_stop(). Non-owning: the source must
  /// outlive the hardware. False with `error` set if the hardware is not unconfigured,
  /// kMaxSources are there already, the source has more than kMaxSourceValues values, or
  /// a source of the same name() is there.
  bool add_source(MeasurementSource& source, std::string& error);
  bool add_source(std::unique_ptr<MeasurementSource> source, std::string& error);
  int source_count() const { return static_cast<int>(sources_.size()); }
  MeasurementSource& source(int s) const { return *sources_[static_cast<std::size_t>(s)].source; }
  /// The source of this name, or nullptr.
  MeasurementSource* find_source(std::string_view name) const;
  /// Replaces the binding of the task's measurements to source values (all or nothing).
  /// False with `error` set -- one line per problem, each "file:line:col: error: field
  /// 'measurements.a.force_z.sensor': ..." (MeasurementBinding::where, field) -- for an
  /// unknown sensor (the known ones listed), an unknown value (the sensor's values listed),
  /// a measurement bound twice, more than kMaxMeasurements, or a hardware that is not
  /// unconfigured.
  bool bind_measurements(const std::vector<MeasurementBinding>& bindings, std::string& error);
  /// The bound measurements, in the order of the bindings.
  int measurement_count() const { return static_cast<int>(bound_.size()); }
  const std::string& measurement_name(int i) const { return bound_[static_cast<std::size_t>(i)].name; }
  /// The measurement of this name, or -1.
  int measurement_index(std::string_view name) const;
  /// The reading of the last read(): the source's value and stamp; valid if the source
  /// said so, its age (now - stamp) is within max_age (if any) and the stamp is not in the
  /// future by more than one read period. Real-time.
  MeasurementReading measurement(int i) const { return readings_[static_cast<std::size_t>(i)]; }
  /// now - stamp at the last read() (ns; large before the first reading arrived).
  std::int64_t measurement_age_ns(int i) const { return ages_[static_cast<std::size_t>(i)]; }
  std::int64_t measurement_max_age_ns(int i) const { return bound_[static_cast<std::size_t>(i)].max_age_ns; }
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
  /// Samples every source and updates the bound readings; false (error state, stop as for a
  /// drive fault) if a source has faulted. Real-time.
  bool read_measurements(std::int64_t now_ns);
  bool start_sources();
  void stop_sources();
  struct Source {
    MeasurementSource* source = nullptr;
    std::unique_ptr<MeasurementSource> owned;
    std::vector<MeasurementReading> latest;  // value_count() entries, allocated in add_source
  };
  struct Bound {
    std::string name;
    int source = 0, value = 0;
    std::int64_t max_age_ns = 0;
  };
  std::vector<Source> sources_;
  std::vector<Bound> bound_;
  std::array<MeasurementReading, kMaxMeasurements> readings_{};
  std::array<std::int64_t, kMaxMeasurements> ages_{};
  std::int64_t last_read_ns_ = 0;
  bool have_read_ = false, sources_started_ = false;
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
  /// Stop requests (a signal handler's counter; nullptr: none): above zero, the move ends in
  /// the cycle that sees it with quick stop to every drive (request_stop()), error "move:
  /// stopped by request".
  const std::atomic<int>* stop_requests = nullptr;
};
/// False with `error` set on a hardware fault, an invalid reading or the timeout.
/// last_write_ns (optional): the clock time of the move's last write(), for the caller to
/// continue the cycle's schedule from it.
bool move_drives_to(RobotHardware& hw, Clock& clock, std::span<const double> target, const MoveSettings& m,
                    std::string& error, std::int64_t* last_write_ns = nullptr);

}  // namespace tasc::hal
