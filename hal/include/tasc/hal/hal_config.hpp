// The hardware configuration file (YAML): which backend, the drives (name, the task
// coordinate or cart wheel each one drives, CANopen node id, encoder resolution, gear
// ratio, velocity limit, mode, EDS/DCF, SDO list, PDO mapping), the bus timing, the sensors (CANopen sensor
// nodes, DDS inputs, the simulated world) and the binding of the task's measurements to sensor values by
// name. Read once at start-up; every error names the file, line, field and value. The format is documented in
// docs/hal.md.
#pragma once

#include <tasc/hal/canopen/eds.hpp>
#include <tasc/hal/config_error.hpp>  // ConfigError
#include <tasc/hal/hardware.hpp>
#include <tasc/hal/wheel_odometry.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace YAML {
class Node;
}

namespace tasc::hal {

enum class BackendKind { sim, socketcan };
enum class DriveKind { joint, wheel };
enum class WheelSide { none, left, right };
/// The NMT state the master leaves the drives in when it stops (canopen.on_exit_nmt).
enum class ExitNmt { pre_operational, stopped, reset_communication };
const char* to_string(ExitNmt e);

/// The CiA 402 mode of a drive (0x6060): the kernel's command is a velocity in rad/s at the
/// output; the master converts it with the drive's units (docs/hal.md "Modes").
enum class DriveMode : std::int8_t { position = 8, velocity = 9, torque = 10 };
const char* to_string(DriveMode m);

/// One entry of a PDO mapping: the object and its length in bits.
struct PdoEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t bits = 0;
  std::uint32_t word() const {
    return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(subindex) << 8) | bits;
  }
};
/// One RPDO or TPDO of a drive (ros2_canopen's `rpdo:` / `tpdo:` entries).
struct PdoConfig {
  int number = 1;  // 1..4: communication 0x1400 / 0x1800 + number - 1, mapping 0x1600 / 0x1A00 + ...
  bool enabled = true;
  std::uint32_t cob_id = 0;
  std::uint8_t transmission = 1;  // 1..240: every n-th SYNC (tasc's master needs 1 for its TPDOs)
  std::vector<PdoEntry> mapping;  // at most 8 entries, 64 bits
  std::string field;              // "drives[i].tpdo.2"
  int bytes() const {
    int b = 0;
    for (const auto& e : mapping) b += e.bits;
    return b / 8;
  }
};
/// One SDO write of a drive's initialisation list (ros2_canopen's `sdo:`).
struct SdoInit {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::int64_t value = 0;
  int size = 0;       // bytes: from the description's DataType, or the entry's `type`
  std::string field;  // "drives[i].sdo[k]"
};

struct DriveConfig {
  std::string name;
  DriveKind kind = DriveKind::joint;
  std::string coordinate;             // a joint: the task's robot coordinate it drives ("arm.q3")
  WheelSide wheel = WheelSide::none;  // a wheel: which side of the differential-drive cart
  int line = 0;                       // the line of its entry in the file (for later errors)
  std::string field;                  // "drives[i]" with i its index in the file: error_prefix(field)
  int node_id = 0;
  double encoder_counts = 4096;  // encoder counts per motor revolution
  double gear_ratio = 1;         // motor revolutions per output revolution
  double max_velocity = 1;       // rad/s at the output
  /// The COB-IDs of the PDO carrying the controlword (rpdo1) and the statusword (tpdo1) and of
  /// the default layout's TPDO2 (0x200/0x180/0x280 + node; with `rpdo:`/`tpdo:` the ones there).
  std::uint32_t rpdo1_cob_id = 0, tpdo1_cob_id = 0, tpdo2_cob_id = 0;
  DriveMode mode = DriveMode::velocity;
  double torque_gain = 0;   // torque mode: N m per rad/s of velocity error (the master's velocity loop)
  double rated_torque = 0;  // torque mode: N m, written to 0x6076 (target torque is in 1/1000 of it)
  double max_torque = 0;    // torque mode: N m, the largest torque the master commands
  /// The vendor's EDS or the device's DCF (`eds:` / `dcf:`), resolved with node_id; null: none.
  std::string description_path;
  std::shared_ptr<const canopen::DeviceDescription> description;
  std::vector<SdoInit> sdo;  // written after the DCF's values, before mode, PDOs and heartbeats
  /// The PDO mapping; empty: the default layout of the mode (pdo_layout()).
  std::vector<PdoConfig> rpdo, tpdo;

  /// Encoder counts per radian of the output: counts = rad * counts_per_rad().
  double counts_per_rad() const { return encoder_counts * gear_ratio / (2 * std::numbers::pi); }
};

struct CanopenConfig {
  std::string interface = "vcan0";
  int master_node_id = 127;      // the master's own heartbeat (drives consume it, 0x1016)
  double sync_period_s = 0.002;  // the control rate
  std::uint32_t sync_cob_id = 0x80;
  int heartbeat_producer_ms = 20;  // written to every drive's 0x1017
  int heartbeat_consumer_ms = 60;  // the master's timeout per drive
  int master_heartbeat_ms = 20;    // the master's heartbeat period (0 = off), a multiple of the SYNC period
  int drive_consumer_ms = 100;     // written to every drive's 0x1016:1 (0 = off); > heartbeat + 1 SYNC
  int max_missed_tpdo = 3;         // SYNC periods without a TPDO1 before a fault
  int sdo_timeout_ms = 50;
  int sdo_retries = 2;
  int enable_timeout_ms = 1000;  // from NMT start to every drive operation enabled
  int stop_timeout_ms = 500;  // the stop sequence: at most this long per step (quick stop, disable, 0x1016)
  ExitNmt on_exit_nmt = ExitNmt::pre_operational;  // the NMT command that ends the stop sequence
};

/// What a sensor does when it goes wrong: its values become invalid (their constraints drop
/// out until it recovers), or it is a fault (the hardware goes to error, quick stop).
enum class SensorReaction { invalid, fault };
enum class SensorKind { canopen, dds, sim };
const char* to_string(SensorKind k);
/// The CiA 301 data types a sensor value can have in a TPDO (little-endian).
enum class SensorValueType { integer16, integer32, unsigned16, unsigned32, real32 };
const char* to_string(SensorValueType t);
int size_of(SensorValueType t);  // bytes

/// One value of a CANopen sensor node: where it is in which TPDO and how it maps to SI.
struct SensorValueConfig {
  std::string name;
  std::uint32_t cob_id = 0;  // the TPDO carrying it (0x181..0x57F, not a drive's)
  int byte = 0;              // offset of its first byte in the frame, 0..7
  SensorValueType type = SensorValueType::integer16;
  double scale = 1, offset = 0;      // value = raw * scale + offset (SI units)
  double min = -1e300, max = 1e300;  // valid range of the value (after scale and offset)
  double freeze_ms = 0;              // 0: off; else a raw value unchanged this long is invalid (stuck)
  int line = 0;
};

struct SensorConfig {
  std::string name;
  SensorKind kind = SensorKind::sim;
  int line = 0;
  // canopen
  int node_id = 0;
  int heartbeat_consumer_ms = 0;                             // 0: no heartbeat supervision
  SensorReaction on_loss = SensorReaction::invalid;          // heartbeat lost, not operational, EMCY
  SensorReaction on_out_of_range = SensorReaction::invalid;  // a value outside [min, max]
  std::vector<SensorValueConfig> values;
  /// Its EDS / DCF (`eds:` / `dcf:`): checked against values (each where a TPDO maps an
  /// object of its type); tasc writes nothing to a sensor node. null: none.
  std::string description_path;
  std::shared_ptr<const canopen::DeviceDescription> description;
  // dds
  std::string topic;
  // dds and sim: the value names if the file lists them (checked again when bound)
  std::vector<std::string> value_names;
  /// Every value name the file gives (canopen: values[].name; dds/sim: value_names).
  std::vector<std::string> known_values() const;
};

struct HalConfig {
  std::string source;        // the file it came from
  std::string field_prefix;  // "hal" when inline in a cell file: fields are named 'hal.drives[0]...'
  BackendKind backend = BackendKind::sim;
  CartGeometry cart;  // the differential-drive cart's geometry (both backends' odometry)
  CanopenConfig canopen;
  /// Joints first (in the order of the file), then the left and the right wheel; each drive
  /// says which task coordinate (joint) or wheel it drives: bind by DriveConfig::coordinate.
  std::vector<DriveConfig> drives;
  std::vector<SensorConfig> sensors;
  /// measurements: task measurement name -> sensor value, in the order of the file.
  struct Measurement {
    std::string measurement, sensor, value;
    double max_age_ms = 0;  // 0: no limit
    int line = 0, column = 0;
  };
  std::vector<Measurement> measurements;

  std::map<std::string, int> lines;  // line (1-based) of each field given: "drives", "cart.track", ...

  int joint_count() const {
    int n = 0;
    for (const auto& d : drives) n += d.kind == DriveKind::joint;
    return n;
  }
  int wheel_count() const { return static_cast<int>(drives.size()) - joint_count(); }
  /// The drive that drives this task coordinate, or -1.
  int drive_of_coordinate(std::string_view coordinate) const;
  const SensorConfig* sensor(std::string_view name) const;
  /// The measurements section as bindings for RobotHardware::bind_measurements(); each
  /// names its file:line:column and field ("measurements.a.force_z") for errors.
  std::vector<MeasurementBinding> measurement_bindings() const;
  /// "file:line:1: error: field 'f': " for errors found after parsing (by a user of the
  /// configuration, e.g. a task that needs other drives); the line of the field if given,
  /// else of its section, else 1.
  std::string error_prefix(const std::string& field) const;
};

/// The RPDOs / TPDOs the master maps: the drive's own, or the default layout of its mode
/// (RPDO1 controlword + target velocity / position / torque, TPDO1 statusword + position
/// actual, TPDO2 velocity actual + modes of operation display).
std::vector<PdoConfig> rpdo_layout(const DriveConfig& d);
std::vector<PdoConfig> tpdo_layout(const DriveConfig& d);

/// One expedited SDO write of a drive's configuration and the field of the configuration
/// that asks for it (for errors).
struct PlannedSdoWrite {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t size = 0;
  std::int64_t value = 0;  // signed for a signed type; the frame carries its low `size` bytes
  std::string field;       // "drives[2].sdo[0]", "drives[2].mode", "canopen.heartbeat_producer_ms", ...
};
/// A drive's SDO configuration in the order it is sent: the DCF's ParameterValue entries
/// (those of writable objects, except the ones the configuration owns: 0x6060, 0x6076,
/// 0x1016, 0x1017, the PDO parameters 0x1400..0x1BFF), the `sdo` list, the mode (0x6060,
/// torque: 0x6076), each PDO with CiA 301's procedure (COB-ID invalid, transmission type,
/// mapping count 0, entries, count, COB-ID valid), the heartbeat producer (0x1017) and the
/// consumer of the master's heartbeat (0x1016:1).
std::vector<PlannedSdoWrite> sdo_plan(const DriveConfig& d, const CanopenConfig& bus);
/// "" if the drive's description (if any) allows every write of the plan; else "node N
/// (drive 'x'): SDO write 0xIIII:SS = V refused by its EDS: file:line: ...", and `field`
/// the field that asked for it.
std::string check_sdo_plan(const DriveConfig& d, const std::vector<PlannedSdoWrite>& plan,
                           std::string* field);

/// Parses a configuration; source names it in errors. Throws ConfigError.
HalConfig parse_hal_config(std::string_view text, const std::string& source);
/// Parses a configuration that is a node of another file (a cell file's inline `hal:`,
/// tasc/hal/yaml_reader.hpp): errors name that file's lines and the fields with the prefix.
HalConfig parse_hal_config(const YAML::Node& root, const std::string& source,
                           const std::string& field_prefix);
/// Reads and parses a file (read_config_file). Throws ConfigError (also when the file cannot be read).
HalConfig load_hal_config(const std::string& path);

/// The largest configuration file read_config_file() takes.
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t{1} << 20;  // 1 MiB
/// The text of a configuration file: a regular file of at most max_bytes, read without
/// waiting (a directory, device such as /dev/zero, FIFO or socket is refused). Throws
/// ConfigError naming the path and the reason (the limit when it is too large).
std::string read_config_file(const std::string& path, std::size_t max_bytes = kMaxConfigFileBytes);

}  // namespace tasc::hal
