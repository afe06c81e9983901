// Simulated CiA 402 drives on a CAN bus: what tasc-simcart plays on vcan0 and what the
// master's tests talk to over an in-memory bus. Each drive has an object dictionary for
// the objects the master configures (0x6060, PDO communication and mapping, 0x1016,
// 0x1017), an expedited SDO server, NMT, the CiA 402 state machine, SYNC-driven cyclic
// synchronous velocity with integrated position, a heartbeat producer, a consumer of the
// master's heartbeat, EMCY on faults and fault injection. Pure: frames and time in,
// frames out.
//
// With the drive's EDS / DCF (DriveConfig::description) its object dictionary is the
// description's: every object it lists with its DefaultValue (the device's power-on value;
// a DCF's ParameterValue is the master's to write), size, AccessType and [LowLimit,
// HighLimit], enforced by the SDO server (aborts 0x06020000 no object, 0x06010002 read only,
// 0x06070010 length, 0x06090031 / 0x06090032 value too high / too low). Modes: cyclic
// synchronous velocity (9), position (8: the target is reached at the next SYNC) and torque
// (10: the target torque in 1/1000 of 0x6076 accelerates an inertia, set_inertia()).
#pragma once

#include <tasc/hal/canopen/can_bus.hpp>
#include <tasc/hal/canopen/cia402.hpp>
#include <tasc/hal/canopen/protocol.hpp>
#include <tasc/hal/canopen/simulated_sensor_node.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/hardware.hpp>

#include <algorithm>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace tasc::hal::canopen {

class SimulatedDrive {
 public:
  SimulatedDrive(const DriveConfig& config, const CanopenConfig& bus);

  /// Power on: boot-up heartbeat, then pre-operational.
  void power_on(std::int64_t now_ns, CanBus& out);
  void on_frame(const CanFrame& f, std::int64_t now_ns, CanBus& out);
  /// Time-driven work: heartbeat, master heartbeat supervision, delayed TPDOs.
  void tick(std::int64_t now_ns, CanBus& out);

  // ----- fault injection -----
  void stop_heartbeat(bool stop) { heartbeat_stopped_ = stop; }
  /// A drive fault: EMCY with the code, then fault reaction -> fault.
  void raise_fault(std::uint16_t code, std::int64_t now_ns, CanBus& out);
  /// Drop the next n TPDO sets (n < 0: until cleared).
  void drop_tpdos(int n) { drop_tpdos_ = n; }
  /// Send the TPDOs this long after the SYNC (0: at once).
  void delay_tpdos(std::int64_t ns) { tpdo_delay_ns_ = ns; }
  void clear_injections();
  /// Quick stop decelerates at this rate (rad/s^2 at the output) instead of stopping at
  /// once, staying in "quick stop active" until standstill, like a real drive's 0x6085 ramp.
  void set_quick_stop_deceleration(double rad_per_s2) { quick_stop_decel_ = rad_per_s2; }
  /// The load's inertia at the output (kg m^2) in torque mode.
  void set_inertia(double kg_m2) { inertia_ = kg_m2; }

  int node() const { return config_.node_id; }
  Cia402State state() const { return state_; }
  NmtState nmt() const { return nmt_; }
  double position_rad() const { return static_cast<double>(position_counts_) / config_.counts_per_rad(); }
  double velocity_rad_s() const { return velocity_counts_ / config_.counts_per_rad(); }
  void set_position_rad(double q) { position_counts_ = static_cast<double>(q * config_.counts_per_rad()); }
  std::int8_t mode() const { return static_cast<std::int8_t>(od_value(0x6060, 0)); }
  std::uint32_t od_value(std::uint16_t index, std::uint8_t sub) const;
  std::uint16_t last_emcy() const { return last_emcy_; }

 private:
  struct Entry {
    std::uint32_t value;
    std::uint8_t size;
    bool writable;
    // From the description: the range of a write (signed values sign-extended).
    bool is_signed = false, has_low = false, has_high = false;
    std::int64_t low = 0, high = 0;
  };
  /// The description's objects (communication only: 0x1000..0x1FFF, at a reset of communication).
  void apply_description(bool communication_only);
  static std::uint32_t key(std::uint16_t i, std::uint8_t s) {
    return (static_cast<std::uint32_t>(i) << 8) | s;
  }
  void reset_communication();
  void handle_sdo(const SdoMessage& m, CanBus& out);
  std::uint32_t sdo_write_check(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                std::uint8_t size);
  void on_sync(std::int64_t now_ns, CanBus& out);
  bool pdo_enabled(std::uint16_t comm) const { return (od_value(comm, 1) & 0x80000000u) == 0; }
  std::uint32_t pdo_cob(std::uint16_t comm) const { return od_value(comm, 1) & 0x7FF; }
  /// Packs the mapped objects of a TPDO (mapping object map) into a frame.
  std::optional<CanFrame> pack(std::uint16_t comm, std::uint16_t map) const;
  void unpack_rpdo(const CanFrame& f);
  void enter_fault(std::uint16_t code, std::int64_t now_ns, CanBus& out);

  DriveConfig config_;
  CanopenConfig bus_;
  std::map<std::uint32_t, Entry> od_;
  NmtState nmt_ = NmtState::boot_up;
  Cia402State state_ = Cia402State::not_ready_to_switch_on;
  std::uint16_t controlword_ = 0, pending_controlword_ = 0;
  std::int32_t pending_target_ = 0;
  bool rpdo_pending_ = false;
  double position_counts_ = 0, velocity_counts_ = 0;
  std::int64_t last_sync_ns_ = -1, last_heartbeat_ns_ = 0, master_seen_ns_ = -1;
  bool heartbeat_stopped_ = false;
  int drop_tpdos_ = 0;
  std::int64_t tpdo_delay_ns_ = 0;
  std::deque<std::pair<std::int64_t, CanFrame>> delayed_;
  std::uint16_t last_emcy_ = 0;
  double quick_stop_decel_ = 0;  // rad/s^2; 0: an ideal drive stops at once
  double inertia_ = 0.05;        // kg m^2 at the output (torque mode)
  std::int32_t pending_position_ = 0;
  std::int16_t pending_torque_ = 0;
};

/// The drives and the CANopen sensor nodes of a configuration on one bus endpoint (the
/// nodes' heartbeat every canopen.heartbeat_producer_ms).
class SimulatedDriveSet {
 public:
  SimulatedDriveSet(const HalConfig& config, CanBus& bus);
  void power_on(std::int64_t now_ns);
  /// Every received frame, then every drive's tick.
  void process(std::int64_t now_ns);
  int size() const { return static_cast<int>(drives_.size()); }
  SimulatedDrive& drive(int i) { return drives_[static_cast<std::size_t>(i)]; }
  /// The drive with this node id, or nullptr.
  SimulatedDrive* by_node(int node);
  int sensor_count() const { return static_cast<int>(sensors_.size()); }
  SimulatedSensorNode& sensor(int k) { return sensors_[static_cast<std::size_t>(k)]; }
  /// The sensor node with this node id or name, or nullptr.
  SimulatedSensorNode* sensor_by_node(int node);
  SimulatedSensorNode* sensor_by_name(std::string_view name);
  /// One fault-injection command (the control socket's and the tests' language):
  ///   heartbeat-stop N | fault N CODE | tpdo-drop N [COUNT] | tpdo-delay N MS |
  ///   bus-off | clear [N]; for a sensor node N: heartbeat-stop N | fault N CODE (its EMCY) |
  ///   freeze N | tpdo-drop N (silent) | value N NAME VALUE (sent instead of the provided one, e.g. out of
  ///   range) | clear [N]
  /// Returns "" on success, otherwise an error message.
  std::string command(const std::string& line, std::int64_t now_ns);

 private:
  std::string sensor_command(SimulatedSensorNode& s, const std::string& verb, std::istream& in);
  CanBus& bus_;
  std::vector<SimulatedDrive> drives_;
  std::vector<SimulatedSensorNode> sensors_;
};

/// Simulated time for a backend's lifecycle waits: the drives and sensor nodes of the set run
/// in 100 us slices while the backend sleeps. `now` starts at 1 s and is the tests' to read.
class DriveSetClock : public Clock {
 public:
  explicit DriveSetClock(SimulatedDriveSet& d) : d_(d) {}
  std::int64_t now_ns() override { return now; }
  void sleep_ns(std::int64_t ns) override {
    const std::int64_t end = now + ns;
    while (now < end) d_.process(now = std::min(end, now + 100'000));
  }
  std::int64_t now = 1'000'000'000;

 private:
  SimulatedDriveSet& d_;
};

}  // namespace tasc::hal::canopen
