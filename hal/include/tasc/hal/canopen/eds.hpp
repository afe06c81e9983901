// CANopen device descriptions (CiA 306): the vendor's EDS, or a DCF (an EDS with the
// values of one configured device: [DeviceComissioning] NodeID, ParameterValue per object).
// tasc's own small INI reader: [DeviceInfo], the object lists ([MandatoryObjects],
// [OptionalObjects], [ManufacturerObjects]: SupportedObjects=N, 1=0x1000, ...), one section
// per object ([1017]) and sub-object ([1018sub1]) with ParameterName, ObjectType, DataType,
// AccessType, LowLimit, HighLimit, DefaultValue, PDOMapping, SubNumber, ParameterValue.
// Values are decimal, 0x hexadecimal or 0 octal, or $NODEID+value (CiA 306 4.6.2).
// Every error is "file:line: error: ..." (ConfigError). Used at start-up only (allocates).
//
// What it is for: every SDO write the master would send is checked against the description
// before it is sent (check_write: the object exists, is writable, the value fits its data
// type and lies in [LowLimit, HighLimit]), and a DCF's ParameterValue entries are the
// device's configuration (configuration_writes()). The simulated drives load the same file.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace tasc::hal::canopen {

/// CiA 306 AccessType. rwr / rww: read-write, mapped in a TPDO / an RPDO.
enum class EdsAccess : std::uint8_t { ro, wo, rw, rwr, rww, constant };
const char* to_string(EdsAccess a);
inline bool writable(EdsAccess a) {
  return a == EdsAccess::wo || a == EdsAccess::rw || a == EdsAccess::rwr || a == EdsAccess::rww;
}

/// CiA 301 basic data types (DataType=0x0007 ...).
namespace data_type {
inline constexpr std::uint16_t boolean = 0x0001, integer8 = 0x0002, integer16 = 0x0003, integer32 = 0x0004,
                               unsigned8 = 0x0005, unsigned16 = 0x0006, unsigned32 = 0x0007, real32 = 0x0008,
                               visible_string = 0x0009, octet_string = 0x000A, unicode_string = 0x000B,
                               domain = 0x000F, integer24 = 0x0010, real64 = 0x0011, integer64 = 0x0015,
                               unsigned24 = 0x0016, unsigned64 = 0x001B;
}
/// "UNSIGNED32", or "0x0123" for a type tasc does not name.
std::string data_type_name(std::uint16_t t);
/// Bytes of a numeric type that fits an expedited SDO (1..4), or 0 (strings, domains, 64-bit).
int expedited_size(std::uint16_t t);
bool is_signed(std::uint16_t t);

struct EdsObject {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::string name;             // ParameterName
  int object_type = 7;          // 0x7 VAR, 0x8 ARRAY, 0x9 RECORD (values are in the sub-objects)
  std::uint16_t data_type = 0;  // DataType
  EdsAccess access = EdsAccess::ro;
  bool pdo_mapping = false;  // PDOMapping=1
  bool has_low = false, has_high = false, has_default = false, has_parameter = false;
  // Numeric values of a type of expedited_size() > 0, as the raw bits zero- or sign-extended
  // (REAL32: its IEEE 754 bits).
  std::int64_t low = 0, high = 0, default_value = 0, parameter_value = 0;
  int line = 0;         // the line of its section header
  int access_line = 0;  // the line of AccessType (the one an access error names)
  int low_line = 0, high_line = 0, type_line = 0, default_line = 0, parameter_line = 0;
  bool is_var() const { return object_type == 7 || object_type == 0x2 /*DOMAIN*/ || object_type == 0x5; }
};

class DeviceDescription {
 public:
  std::string source;  // the file
  bool dcf = false;    // a DCF: [DeviceComissioning] with its NodeID
  int node_id = 0;     // the node id the $NODEID expressions were resolved with
  std::string vendor_name, product_name;

  /// The object, or nullptr. A VAR is index:0.
  const EdsObject* find(std::uint16_t index, std::uint8_t subindex) const;
  const std::map<std::uint32_t, EdsObject>& objects() const { return objects_; }
  /// "" if an expedited SDO download of value with size bytes to index:sub is allowed;
  /// else why not, as "file:line: object 0x6083:00 'Profile acceleration': ..." (the line
  /// of the field that forbids it: AccessType, HighLimit, LowLimit, DataType, the header).
  std::string check_write(std::uint16_t index, std::uint8_t subindex, std::int64_t value, int size) const;
  /// The DCF's ParameterValue entries of writable numeric objects, in index order.
  std::vector<const EdsObject*> configuration_writes() const;
  /// "file:line" of an object.
  std::string where(const EdsObject& o) const { return source + ":" + std::to_string(o.line); }

  static std::uint32_t key(std::uint16_t index, std::uint8_t sub) {
    return (static_cast<std::uint32_t>(index) << 8) | sub;
  }
  std::map<std::uint32_t, EdsObject> objects_;  // VARs and sub-objects (ARRAY/RECORD headers too)
};

/// The largest EDS / DCF file tasc reads, and the most objects it holds.
inline constexpr std::size_t kMaxEdsFileBytes = std::size_t{4} << 20;  // 4 MiB
inline constexpr int kMaxEdsObjects = 20000;                           // sections

/// Parses an EDS or DCF. node_id resolves $NODEID (1..127; a DCF's own NodeID must equal it
/// if given). Throws ConfigError "source:line: error: ...".
DeviceDescription parse_device_description(std::string_view text, const std::string& source, int node_id);
/// Reads (read_config_file's rules, at most kMaxEdsFileBytes) and parses a file.
std::shared_ptr<const DeviceDescription> load_device_description(const std::string& path, int node_id);

/// Parses a CiA 306 value: decimal, 0x hex, 0 octal, optionally negative, or $NODEID+value /
/// value+$NODEID (case-insensitive; node_id 0: $NODEID is an error). false and why on error.
bool parse_eds_value(std::string_view text, int node_id, std::int64_t& out, std::string& why);

}  // namespace tasc::hal::canopen
