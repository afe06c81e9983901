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

#include <array>
#include <cstdint>
#include <span>
#include <string>

namespace tasc::hal {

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

struct CartPose {
  double x = 0, y = 0, heading = 0;  // the cart frame in the world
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
  virtual CartPose cart_pose() const { return {}; }

 protected:
  // Backends implement these; a false return moves to error with fault_ set.
  virtual bool on_configure() = 0;
  virtual bool on_activate() = 0;
  virtual bool on_deactivate() = 0;
  virtual bool on_recover() = 0;
  virtual bool on_read(std::int64_t now_ns) = 0;
  virtual bool on_write(std::int64_t now_ns, std::span<const double> velocity) = 0;
  void set_fault(int drive, std::uint32_t code, const char* message);  // copies, no allocation
  HardwareFault fault_;

 private:
  bool transition(bool ok, LifecycleState next);
  LifecycleState state_ = LifecycleState::unconfigured;
};

}  // namespace tasc::hal
