#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/simulated_robot.hpp>
#include <tasc/hal/yaml_reader.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <set>
#include <sstream>

namespace tasc::hal {

const char* to_string(ExitNmt e) {
  switch (e) {
    case ExitNmt::pre_operational: return "pre_operational";
    case ExitNmt::stopped: return "stopped";
    case ExitNmt::reset_communication: return "reset_communication";
  }
  return "?";
}

const char* to_string(SensorKind k) {
  switch (k) {
    case SensorKind::canopen: return "canopen";
    case SensorKind::dds: return "dds";
    case SensorKind::sim: return "sim";
  }
  return "?";
}

const char* to_string(SensorValueType t) {
  switch (t) {
    case SensorValueType::integer16: return "INTEGER16";
    case SensorValueType::integer32: return "INTEGER32";
    case SensorValueType::unsigned16: return "UNSIGNED16";
    case SensorValueType::unsigned32: return "UNSIGNED32";
    case SensorValueType::real32: return "REAL32";
  }
  return "?";
}

int size_of(SensorValueType t) {
  return t == SensorValueType::integer16 || t == SensorValueType::unsigned16 ? 2 : 4;
}

std::vector<std::string> SensorConfig::known_values() const {
  if (kind != SensorKind::canopen) return value_names;
  std::vector<std::string> v;
  for (const auto& x : values) v.push_back(x.name);
  return v;
}

int HalConfig::drive_of_coordinate(std::string_view coordinate) const {
  for (std::size_t i = 0; i < drives.size(); ++i)
    if (drives[i].kind == DriveKind::joint && drives[i].coordinate == coordinate) return static_cast<int>(i);
  return -1;
}

const SensorConfig* HalConfig::sensor(std::string_view name) const {
  for (const auto& s : sensors)
    if (s.name == name) return &s;
  return nullptr;
}

std::vector<MeasurementBinding> HalConfig::measurement_bindings() const {
  std::vector<MeasurementBinding> out;
  for (const auto& m : measurements)
    out.push_back({m.measurement, m.sensor, m.value,
                   static_cast<std::int64_t>(std::llround(m.max_age_ms * 1e6)),
                   source + ":" + std::to_string(m.line) + ":" + std::to_string(m.column),
                   "measurements." + m.measurement});
  return out;
}

std::string HalConfig::error_prefix(const std::string& field) const {
  int line = lines.count("") ? lines.at("") : 1;
  for (std::string f = field;; f = f.substr(0, f.rfind('.'))) {
    if (const auto it = lines.find(f); it != lines.end()) {
      line = it->second;
      break;
    }
    if (f.find('.') == std::string::npos) break;
  }
  return source + ":" + std::to_string(line) + ":1: error: field '" +
         yaml::Reader::join(field_prefix, field) + "': ";
}

namespace {

class Parser : public yaml::Reader {
 public:
  using yaml::Reader::Reader;

  std::vector<std::string> name_list(const YAML::Node& n, const std::string& field) {
    field_ = field;
    if (!n.IsSequence() || n.size() == 0) fail(n, field, "expected a non-empty list of names");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string f = field + "[" + std::to_string(i) + "]";
      const std::string v = name(n[i], f);
      for (const auto& o : out)
        if (o == v) fail(n[i], f, "duplicate value name '" + v + "'");
      out.push_back(v);
    }
    if (static_cast<int>(out.size()) > kMaxSourceValues)
      fail(n, field, "at most " + std::to_string(kMaxSourceValues) + " values");
    return out;
  }

  void sensor_value(const YAML::Node& n, const std::string& f, SensorValueConfig& v) {
    require_map(n, f, {"name", "cob_id", "byte", "type", "scale", "offset", "min", "max", "freeze_ms"});
    v.line = line_of(n);
    const auto need = [&](const char* key) {
      const auto x = n[key];
      if (!x) fail(n, f + "." + key, "missing");
      return x;
    };
    v.name = name(need("name"), f + ".name");
    v.cob_id = static_cast<std::uint32_t>(integer(need("cob_id"), f + ".cob_id", 0x181, 0x57F));
    v.byte = static_cast<int>(integer(need("byte"), f + ".byte", 0, 7));
    v.type = choice<SensorValueType>(need("type"), f + ".type",
                                     {{"INTEGER16", SensorValueType::integer16},
                                      {"INTEGER32", SensorValueType::integer32},
                                      {"UNSIGNED16", SensorValueType::unsigned16},
                                      {"UNSIGNED32", SensorValueType::unsigned32},
                                      {"REAL32", SensorValueType::real32}});
    if (v.byte + size_of(v.type) > 8)
      fail(n["byte"], f + ".byte",
           "a " + std::string(to_string(v.type)) + " at byte " + std::to_string(v.byte) +
               " does not fit in the 8 bytes of a frame");
    if (const auto x = n["scale"]) {
      v.scale = number(x, f + ".scale", -1e12, 1e12);
      if (v.scale == 0) fail(x, f + ".scale", "must not be 0");
    }
    if (const auto x = n["offset"]) v.offset = number(x, f + ".offset", -1e12, 1e12, false);
    if (const auto x = n["min"]) v.min = number(x, f + ".min", -1e15, 1e15, false);
    if (const auto x = n["max"]) v.max = number(x, f + ".max", -1e15, 1e15, false);
    if (n["min"] && n["max"] && !(v.min < v.max)) fail(n["max"], f + ".max", "must exceed min");
    if (const auto x = n["freeze_ms"]) v.freeze_ms = number(x, f + ".freeze_ms", 0, 3.6e6, false);
  }

  void sensors(const YAML::Node& list, HalConfig& c) {
    field_ = "sensors";
    if (!list.IsSequence()) fail(list, "sensors", "expected a list");
    if (static_cast<int>(list.size()) > kMaxSources)
      fail(list, "sensors", "at most " + std::to_string(kMaxSources) + " sensors");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node n = list[i];
      const std::string f = "sensors[" + std::to_string(i) + "]";
      if (!n.IsMap()) fail(n, f, "expected a mapping");
      SensorConfig sc;
      sc.line = line_of(n);
      c.lines[f] = sc.line;
      const auto k = n["kind"];
      if (!k) fail(n, f + ".kind", "missing (canopen, dds or sim)");
      sc.kind = choice<SensorKind>(
          k, f + ".kind",
          {{"canopen", SensorKind::canopen}, {"dds", SensorKind::dds}, {"sim", SensorKind::sim}});
      switch (sc.kind) {
        case SensorKind::canopen:
          require_map(n, f,
                      {"name", "kind", "node_id", "heartbeat_consumer_ms", "on_loss", "on_out_of_range",
                       "values", "eds", "dcf"});
          break;
        case SensorKind::dds: require_map(n, f, {"name", "kind", "topic", "values"}); break;
        case SensorKind::sim: require_map(n, f, {"name", "kind", "values"}); break;
      }
      const auto nm = n["name"];
      if (!nm) fail(n, f + ".name", "missing");
      sc.name = name(nm, f + ".name");
      for (const auto& o : c.sensors)
        if (o.name == sc.name) fail(nm, f + ".name", "duplicate sensor name '" + sc.name + "'");
      const auto vals = n["values"];
      if (sc.kind == SensorKind::canopen) {
        if (c.backend != BackendKind::socketcan)
          fail(k, f + ".kind", "a CANopen sensor node needs 'backend: socketcan'");
        const auto id = n["node_id"];
        if (!id) fail(n, f + ".node_id", "missing");
        sc.node_id = static_cast<int>(integer(id, f + ".node_id", 1, 127));
        if (const auto v = n["heartbeat_consumer_ms"])
          sc.heartbeat_consumer_ms = static_cast<int>(integer(v, f + ".heartbeat_consumer_ms", 0, 65535));
        const std::initializer_list<std::pair<const char*, SensorReaction>> reactions = {
            {"invalid", SensorReaction::invalid}, {"fault", SensorReaction::fault}};
        if (const auto v = n["on_loss"]) sc.on_loss = choice<SensorReaction>(v, f + ".on_loss", reactions);
        if (const auto v = n["on_out_of_range"])
          sc.on_out_of_range = choice<SensorReaction>(v, f + ".on_out_of_range", reactions);
        if (!vals) fail(n, f + ".values", "missing");
        field_ = f + ".values";
        if (!vals.IsSequence() || vals.size() == 0) fail(vals, f + ".values", "expected a non-empty list");
        if (static_cast<int>(vals.size()) > kMaxSourceValues)
          fail(vals, f + ".values", "at most " + std::to_string(kMaxSourceValues) + " values");
        for (std::size_t j = 0; j < vals.size(); ++j) {
          const std::string vf = f + ".values[" + std::to_string(j) + "]";
          SensorValueConfig v;
          sensor_value(vals[j], vf, v);
          for (const auto& o : sc.values) {
            if (o.name == v.name)
              fail(vals[j]["name"], vf + ".name", "duplicate value name '" + v.name + "'");
            if (o.cob_id == v.cob_id && v.byte < o.byte + size_of(o.type) &&
                o.byte < v.byte + size_of(v.type))
              fail(vals[j]["byte"], vf + ".byte",
                   "overlaps value '" + o.name + "' in COB-ID 0x" + hex(v.cob_id) + " (bytes " +
                       std::to_string(o.byte) + ".." + std::to_string(o.byte + size_of(o.type) - 1) + ")");
          }
          sc.values.push_back(v);
        }
        sensor_description(n, f, sc);
      } else {
        if (sc.kind == SensorKind::dds) {
          const auto t = n["topic"];
          if (!t) fail(n, f + ".topic", "missing");
          sc.topic = text(t, f + ".topic");
        }
        if (vals) sc.value_names = name_list(vals, f + ".values");
      }
      c.sensors.push_back(std::move(sc));
    }
  }

  /// A sensor node's EDS / DCF: tasc writes nothing to it, but every value must be where the
  /// description's TPDOs put an object of its type (COB-ID enabled, the byte, the data type).
  void sensor_description(const YAML::Node& n, const std::string& f, SensorConfig& sc) {
    if (n["eds"] && n["dcf"]) fail(n["dcf"], f + ".dcf", "a sensor has either 'eds' or 'dcf', not both");
    const YAML::Node v = n["eds"] ? n["eds"] : n["dcf"];
    if (!v) return;
    const std::string field = f + (n["eds"] ? ".eds" : ".dcf");
    sc.description_path = relative_path(text(v, field));
    try {
      sc.description = canopen::load_device_description(sc.description_path, sc.node_id);
    } catch (const ConfigError& e) {
      fail(v, field, std::string("node ") + std::to_string(sc.node_id) + ": " + e.what());
    }
    const canopen::DeviceDescription& d = *sc.description;
    const auto value = [](const canopen::EdsObject* o) {
      return !o ? std::int64_t{-1} : o->has_parameter ? o->parameter_value : o->default_value;
    };
    const auto type_of = [](SensorValueType t) {
      switch (t) {
        case SensorValueType::integer16: return canopen::data_type::integer16;
        case SensorValueType::integer32: return canopen::data_type::integer32;
        case SensorValueType::unsigned16: return canopen::data_type::unsigned16;
        case SensorValueType::unsigned32: return canopen::data_type::unsigned32;
        case SensorValueType::real32: return canopen::data_type::real32;
      }
      return std::uint16_t{0};
    };
    for (std::size_t j = 0; j < sc.values.size(); ++j) {
      const SensorValueConfig& x = sc.values[j];
      const YAML::Node at = n["values"][j];
      const std::string vf = f + ".values[" + std::to_string(j) + "]";
      std::string tpdos;
      int number = -1;
      for (int k = 0; k < 512; ++k) {
        const std::int64_t cob = value(d.find(static_cast<std::uint16_t>(0x1800 + k), 1));
        if (cob < 0) continue;
        char b[48];
        std::snprintf(b, sizeof b, "%s0x%04X:01 = 0x%llX", tpdos.empty() ? "" : ", ", 0x1800 + k,
                      static_cast<unsigned long long>(cob));
        tpdos += b;
        if ((cob & 0x80000000LL) == 0 && (cob & 0x7FF) == x.cob_id) number = k;
      }
      if (number < 0)
        fail(at["cob_id"], vf + ".cob_id",
             "node " + std::to_string(sc.node_id) + ": COB-ID 0x" + hex(x.cob_id) +
                 " is no enabled TPDO of " + d.source + " (" + (tpdos.empty() ? "it has no TPDO" : tpdos) +
                 ")");
      const auto map = static_cast<std::uint16_t>(0x1A00 + number);
      const std::int64_t count = value(d.find(map, 0));
      int byte = 0;
      const canopen::EdsObject* entry = nullptr;
      for (std::int64_t s = 1; s <= count && byte <= x.byte; ++s) {
        const canopen::EdsObject* e = d.find(map, static_cast<std::uint8_t>(s));
        const std::int64_t w = value(e);
        if (byte == x.byte) entry = e;
        byte += static_cast<int>((w & 0xFF) / 8);
      }
      char id[16];
      std::snprintf(id, sizeof id, "0x%04X", static_cast<unsigned>(map));
      if (!entry)
        fail(at["byte"], vf + ".byte",
             "node " + std::to_string(sc.node_id) + ": no object of " + d.source + "'s mapping " + id +
                 " starts at byte " + std::to_string(x.byte));
      const auto w = static_cast<std::uint32_t>(value(entry));
      const canopen::EdsObject* o =
          d.find(static_cast<std::uint16_t>(w >> 16), static_cast<std::uint8_t>(w >> 8));
      if (!o || o->data_type != type_of(x.type))
        fail(at["type"], vf + ".type",
             "node " + std::to_string(sc.node_id) + ": " + to_string(x.type) + ", but " + d.source + ":" +
                 std::to_string(entry->has_parameter ? entry->parameter_line : entry->default_line) +
                 " maps " +
                 (o ? "'" + o->name + "' (" + canopen::data_type_name(o->data_type) + ")"
                    : "an unknown object") +
                 " at byte " + std::to_string(x.byte));
    }
  }

  /// A CANopen sensor node's node id and COB-IDs against the drives', the master's, SYNC's
  /// and the other nodes' (after the drives are known).
  void check_sensor_ids(const YAML::Node& list, const HalConfig& c) {
    std::map<std::uint32_t, std::string> used;  // COB-ID -> who
    const auto own = [&](std::uint32_t id, const std::string& who) { used.emplace(id, who); };
    own(0, "NMT");
    own(c.canopen.sync_cob_id, "SYNC");
    own(0x700u + static_cast<std::uint32_t>(c.canopen.master_node_id), "the master's heartbeat");
    for (const auto& d : c.drives) {
      const auto node = static_cast<std::uint32_t>(d.node_id);
      for (const auto& p : rpdo_layout(d))
        if (p.enabled) own(p.cob_id, "drive '" + d.name + "' RPDO" + std::to_string(p.number));
      for (const auto& p : tpdo_layout(d))
        if (p.enabled) own(p.cob_id, "drive '" + d.name + "' TPDO" + std::to_string(p.number));
      own(0x80 + node, "drive '" + d.name + "' EMCY");
      own(0x580 + node, "drive '" + d.name + "' SDO");
      own(0x600 + node, "drive '" + d.name + "' SDO");
      own(0x700 + node, "drive '" + d.name + "' heartbeat");
    }
    for (std::size_t i = 0; i < c.sensors.size(); ++i) {
      const SensorConfig& s = c.sensors[i];
      if (s.kind != SensorKind::canopen) continue;
      const YAML::Node n = list[i];
      const std::string f = "sensors[" + std::to_string(i) + "]";
      if (s.node_id == c.canopen.master_node_id) fail(n["node_id"], f + ".node_id", "the master's node id");
      for (const auto& d : c.drives)
        if (d.node_id == s.node_id)
          fail(n["node_id"], f + ".node_id", "the node id of drive '" + d.name + "'");
      const auto node = static_cast<std::uint32_t>(s.node_id);
      for (const auto& [id, what] : {std::pair{0x80 + node, "EMCY"}, std::pair{0x580 + node, "SDO"},
                                     std::pair{0x600 + node, "SDO"}, std::pair{0x700 + node, "heartbeat"}})
        if (const auto it = used.find(id); it != used.end())
          fail(n["node_id"], f + ".node_id",
               "its " + std::string(what) + " COB-ID 0x" + hex(id) + " is " + it->second + "'s");
      std::set<std::uint32_t> mine;
      for (std::size_t j = 0; j < s.values.size(); ++j) {
        const std::uint32_t id = s.values[j].cob_id;
        if (const auto it = used.find(id); it != used.end() && !mine.count(id))
          fail(n["values"][j]["cob_id"], f + ".values[" + std::to_string(j) + "].cob_id",
               "COB-ID 0x" + hex(id) + " is used by " + it->second);
        mine.insert(id);
      }
      for (const auto id : mine) used.emplace(id, "sensor '" + s.name + "'");
      used.emplace(0x80 + node, "sensor '" + s.name + "' EMCY");
      used.emplace(0x580 + node, "sensor '" + s.name + "' SDO");
      used.emplace(0x600 + node, "sensor '" + s.name + "' SDO");
      used.emplace(0x700 + node, "sensor '" + s.name + "' heartbeat");
    }
  }

  void measurements(const YAML::Node& m, HalConfig& c) {
    field_ = "measurements";
    if (!m.IsMap())
      fail(m, "measurements", "expected a mapping: task measurement -> {sensor, value, max_age_ms}");
    for (const auto& kv : m) {
      const std::string task_name = name(kv.first, "measurements");
      const std::string f = "measurements." + task_name;
      for (const auto& o : c.measurements)
        if (o.measurement == task_name)
          fail(kv.first, f, "measurement bound twice (first at line " + std::to_string(o.line) + ")");
      const YAML::Node b = kv.second;
      require_map(b, f, {"sensor", "value", "max_age_ms"});
      HalConfig::Measurement x;
      x.measurement = task_name;
      x.line = kv.first.Mark().line + 1;
      x.column = kv.first.Mark().column + 1;
      c.lines[f] = x.line;
      const auto sn = b["sensor"];
      if (!sn) fail(b, f + ".sensor", "missing");
      x.sensor = name(sn, f + ".sensor");
      const auto vn = b["value"];
      if (!vn) fail(b, f + ".value", "missing");
      x.value = name(vn, f + ".value");
      if (const auto a = b["max_age_ms"]) x.max_age_ms = number(a, f + ".max_age_ms", 0, 3.6e6, false);
      const SensorConfig* s = c.sensor(x.sensor);
      if (!s) {
        std::string known;
        for (const auto& o : c.sensors) known += (known.empty() ? "" : ", ") + o.name;
        fail(sn, f + ".sensor",
             "unknown sensor '" + x.sensor +
                 "' (known: " + (known.empty() ? "none: add a 'sensors' entry" : known) + ")");
      }
      const auto known = s->known_values();
      if (!known.empty() && std::find(known.begin(), known.end(), x.value) == known.end()) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        fail(vn, f + ".value",
             "sensor '" + x.sensor + "' has no value '" + x.value + "' (its values: " + list + ")");
      }
      if (static_cast<int>(c.measurements.size()) >= kMaxMeasurements)
        fail(kv.first, f, "at most " + std::to_string(kMaxMeasurements) + " measurements");
      c.measurements.push_back(x);
    }
  }

  /// The fields of a drive that are read once its node id (and description) is known.
  // (std::optional, never assigned: a YAML::Node's operator= writes into the node it refers to,
  // which a copy of the defaults shares.)
  struct DriveNodes {
    std::optional<YAML::Node> eds, dcf, sdo, rpdo, tpdo;
  };
  static void set(std::optional<YAML::Node>& o, const YAML::Node& v) {
    o.reset();
    o.emplace(v);
  }

  void drive_fields(const YAML::Node& n, const std::string& f, DriveConfig& d, bool defaults,
                    DriveNodes& nodes) {
    if (const auto v = n["mode"])
      d.mode = choice<DriveMode>(v, f + ".mode",
                                 {{"velocity", DriveMode::velocity},
                                  {"position", DriveMode::position},
                                  {"torque", DriveMode::torque},
                                  {"9", DriveMode::velocity},
                                  {"8", DriveMode::position},
                                  {"10", DriveMode::torque}});
    if (const auto v = n["torque_gain"])
      d.torque_gain = number(v, f + ".torque_gain", 0, 1e6, true, "N m per rad/s");
    if (const auto v = n["rated_torque"])
      d.rated_torque = number(v, f + ".rated_torque", 0, 1e6, true, "N m");
    if (const auto v = n["max_torque"]) d.max_torque = number(v, f + ".max_torque", 0, 1e6, true, "N m");
    if (n["eds"] && n["dcf"]) fail(n["dcf"], f + ".dcf", "a drive has either 'eds' or 'dcf', not both");
    if (const auto v = n["eds"]) set(nodes.eds, v), nodes.dcf.reset();
    if (const auto v = n["dcf"]) set(nodes.dcf, v), nodes.eds.reset();
    if (const auto v = n["sdo"]) set(nodes.sdo, v);
    if (const auto v = n["rpdo"]) set(nodes.rpdo, v);
    if (const auto v = n["tpdo"]) set(nodes.tpdo, v);
    if (const auto v = n["encoder_counts"])
      d.encoder_counts = static_cast<double>(integer(v, f + ".encoder_counts", 1, 1LL << 30));
    if (const auto v = n["gear_ratio"]) d.gear_ratio = number(v, f + ".gear_ratio", 0, 1e6);
    if (const auto v = n["max_velocity"]) d.max_velocity = number(v, f + ".max_velocity", 0, 1e4);
    if (defaults) return;
    if (const auto v = n["name"]) d.name = text(v, f + ".name");
    if (const auto v = n["kind"])
      fail(v, f + ".kind",
           "replaced by 'coordinate: <the task's joint coordinate>' (e.g. arm.q3) or 'wheel: left|right'");
    const auto coord = n["coordinate"];
    const auto wheel = n["wheel"];
    if (coord && wheel)
      fail(wheel, f + ".wheel", "a drive has either 'coordinate' (a joint) or 'wheel', not both");
    if (!coord && !wheel)
      fail(n, f + ".coordinate",
           "missing: the task coordinate this joint drives (e.g. arm.q3), or 'wheel: left|right'");
    if (coord) {
      d.kind = DriveKind::joint;
      d.coordinate = name(coord, f + ".coordinate");
    } else {
      d.kind = DriveKind::wheel;
      const std::string w = text(wheel, f + ".wheel");
      if (w == "left")
        d.wheel = WheelSide::left;
      else if (w == "right")
        d.wheel = WheelSide::right;
      else
        fail(wheel, f + ".wheel", "expected 'left' or 'right'");
    }
    const auto id = n["node_id"];
    if (!id) fail(n, f + ".node_id", "missing");
    d.node_id = static_cast<int>(integer(id, f + ".node_id", 1, 127));
    const auto cob = [&](const char* key, std::uint32_t& out, std::uint32_t base) {
      out = base + static_cast<std::uint32_t>(d.node_id);
      if (const auto v = n[key]) out = static_cast<std::uint32_t>(integer(v, f + "." + key, 0x181, 0x57F));
    };
    cob("rpdo1_cob_id", d.rpdo1_cob_id, 0x200);
    cob("tpdo1_cob_id", d.tpdo1_cob_id, 0x180);
    cob("tpdo2_cob_id", d.tpdo2_cob_id, 0x280);
    for (const char* key : {"rpdo1_cob_id", "tpdo1_cob_id", "tpdo2_cob_id"})
      if (n[key] && (nodes.rpdo || nodes.tpdo))
        fail(n[key], f + "." + key, "with 'rpdo'/'tpdo' the COB-IDs are theirs (rpdo: {1: {cob_id: ...}})");
    device(n, f, d, nodes);
    // A velocity limit must be representable in the 32-bit target velocity.
    if (d.max_velocity * d.counts_per_rad() > 2147483647.0)
      fail(n, f + ".max_velocity",
           "exceeds the 32-bit target velocity at this encoder resolution and gear ratio");
  }

  /// A path in the configuration: relative to the directory of the file that names it.
  std::string relative_path(const std::string& path) const {
    if (path.empty() || path.front() == '/') return path;
    const auto slash = source().rfind('/');
    return slash == std::string::npos ? path : source().substr(0, slash + 1) + path;
  }

  static bool signed_type(const std::string& t) { return t.rfind("INTEGER", 0) == 0; }

  /// The object's length in bits for a PDO entry without a description: CiA 402's objects.
  static int known_bits(std::uint16_t index) {
    switch (index) {
      case 0x6060:
      case 0x6061: return 8;
      case 0x6040:
      case 0x6041:
      case 0x6071:
      case 0x6077: return 16;
      case 0x6064:
      case 0x606C:
      case 0x607A:
      case 0x60FF: return 32;
      default: return 0;
    }
  }

  static std::string object_id(std::uint16_t index, std::uint8_t sub) {
    char b[16];
    std::snprintf(b, sizeof b, "0x%04X:%02X", static_cast<unsigned>(index), static_cast<unsigned>(sub));
    return b;
  }

  /// The drive's description, SDO list, PDO mapping and the mode's fields.
  void device(const YAML::Node& n, const std::string& f, DriveConfig& d, const DriveNodes& nodes) {
    if (d.name.empty()) d.name = "drive" + std::to_string(d.node_id);
    const canopen::DeviceDescription* desc = nullptr;
    if (nodes.eds || nodes.dcf) {
      const YAML::Node v = nodes.eds ? *nodes.eds : *nodes.dcf;
      const std::string field = f + (nodes.eds ? ".eds" : ".dcf");
      d.description_path = relative_path(text(v, field));
      try {
        d.description = canopen::load_device_description(d.description_path, d.node_id);
      } catch (const ConfigError& e) {
        fail(v, field, std::string("node ") + std::to_string(d.node_id) + ": " + e.what());
      }
      if (nodes.dcf && !d.description->dcf)
        fail(v, field, "'" + d.description_path + "' has no [DeviceComissioning]: an EDS, give it as 'eds'");
      desc = d.description.get();
    }
    if (d.mode == DriveMode::torque) {
      if (d.torque_gain == 0)
        fail(n, f + ".torque_gain", "missing: mode torque needs the velocity loop's gain (N m per rad/s)");
      if (d.rated_torque == 0)
        fail(n, f + ".rated_torque", "missing: mode torque needs the motor's rated torque (N m)");
      if (d.max_torque == 0) d.max_torque = d.rated_torque;
      if (d.max_torque > 32.767 * d.rated_torque)
        fail(n["max_torque"] ? n["max_torque"] : n, f + ".max_torque",
             "exceeds the 16-bit target torque (32.767 times rated_torque)");
    }
    if (nodes.sdo) sdo_list(*nodes.sdo, f + ".sdo", d, desc);
    if (nodes.rpdo) d.rpdo = pdos(*nodes.rpdo, f + ".rpdo", d, desc, true);
    if (nodes.tpdo) d.tpdo = pdos(*nodes.tpdo, f + ".tpdo", d, desc, false);
    const YAML::Node rpdo_at = nodes.rpdo ? *nodes.rpdo : n, tpdo_at = nodes.tpdo ? *nodes.tpdo : n;
    // What the master needs in the PDOs, whichever layout.
    const auto find = [](const std::vector<PdoConfig>& ps, std::uint16_t index) -> const PdoConfig* {
      for (const auto& p : ps)
        for (const auto& e : p.mapping)
          if (p.enabled && e.index == index && e.subindex == 0) return &p;
      return nullptr;
    };
    const auto rp = rpdo_layout(d), tp = tpdo_layout(d);
    const std::uint16_t target = d.mode == DriveMode::velocity   ? 0x60FF
                                 : d.mode == DriveMode::position ? 0x607A
                                                                 : 0x6071;
    const char* target_name = d.mode == DriveMode::velocity   ? "target velocity"
                              : d.mode == DriveMode::position ? "target position"
                                                              : "target torque";
    const auto need = [&](const PdoConfig* p, const YAML::Node& at, const std::string& field,
                          const std::string& what) {
      if (!p) fail(at, field, what + " is mapped in no enabled PDO; the master needs it");
      return p;
    };
    d.rpdo1_cob_id = need(find(rp, 0x6040), rpdo_at, f + ".rpdo", "0x6040 (controlword)")->cob_id;
    need(find(rp, target), rpdo_at, f + ".rpdo",
         object_id(target, 0).substr(0, 6) + " (" + target_name + ", mode " + to_string(d.mode) + ")");
    const PdoConfig* status = need(find(tp, 0x6041), tpdo_at, f + ".tpdo", "0x6041 (statusword)");
    d.tpdo1_cob_id = status->cob_id;
    need(find(tp, 0x6064), tpdo_at, f + ".tpdo", "0x6064 (position actual value)");
    d.tpdo2_cob_id = need(find(tp, 0x606C), tpdo_at, f + ".tpdo", "0x606C (velocity actual value)")->cob_id;
    if (status->transmission != 1)
      fail(tpdo_at, f + ".tpdo",
           "the TPDO with the statusword must have transmission 1 (every SYNC): the master supervises it");
  }

  void sdo_list(const YAML::Node& list, const std::string& f, DriveConfig& d,
                const canopen::DeviceDescription* desc) {
    if (!list.IsSequence()) fail(list, f, "expected a list of {index, sub_index, value}");
    if (list.size() > 256) fail(list, f, "at most 256 entries");
    for (std::size_t k = 0; k < list.size(); ++k) {
      const YAML::Node e = list[k];
      const std::string ef = f + "[" + std::to_string(k) + "]";
      require_map(e, ef, {"index", "sub_index", "value", "type"});
      lines_[ef] = line_of(e);
      SdoInit w;
      w.field = ef;
      if (!e["index"]) fail(e, ef + ".index", "missing");
      w.index = static_cast<std::uint16_t>(integer(e["index"], ef + ".index", 0x1000, 0xFFFF));
      if (e["sub_index"])
        w.subindex = static_cast<std::uint8_t>(integer(e["sub_index"], ef + ".sub_index", 0, 255));
      if (!e["value"]) fail(e, ef + ".value", "missing");
      const char* owner = w.index == 0x6060                          ? "mode"
                          : w.index == 0x6076                        ? "rated_torque"
                          : w.index == 0x1016                        ? "canopen.drive_consumer_ms"
                          : w.index == 0x1017                        ? "canopen.heartbeat_producer_ms"
                          : (w.index >= 0x1400 && w.index <= 0x1BFF) ? "rpdo / tpdo"
                                                                     : nullptr;
      if (owner)
        fail(e["index"], ef + ".index",
             object_id(w.index, w.subindex) + " is set by '" + owner + "', not by the sdo list");
      std::string type;
      if (const auto t = e["type"])
        type = choice<std::string>(t, ef + ".type",
                                   {{"INTEGER8", "INTEGER8"},
                                    {"INTEGER16", "INTEGER16"},
                                    {"INTEGER32", "INTEGER32"},
                                    {"UNSIGNED8", "UNSIGNED8"},
                                    {"UNSIGNED16", "UNSIGNED16"},
                                    {"UNSIGNED32", "UNSIGNED32"},
                                    {"REAL32", "REAL32"}});
      const canopen::EdsObject* o = desc ? desc->find(w.index, w.subindex) : nullptr;
      if (desc && !o)
        fail(e["index"], ef + ".index",
             "node " + std::to_string(d.node_id) + " (drive '" + d.name + "'): object " +
                 object_id(w.index, w.subindex) + " is not in its " + (desc->dcf ? "DCF" : "EDS") + " " +
                 desc->source);
      if (o) {
        if (!type.empty() && type != canopen::data_type_name(o->data_type))
          fail(e["type"], ef + ".type",
               type + ", but " + desc->where(*o) + " says " + canopen::data_type_name(o->data_type));
        type = canopen::data_type_name(o->data_type);
        w.size = canopen::expedited_size(o->data_type);
      }
      if (type.empty())
        fail(e, ef + ".type", "missing: without the drive's 'eds' or 'dcf' give the object's type");
      if (!o) w.size = type.find("8") != std::string::npos ? 1 : type.find("16") != std::string::npos ? 2 : 4;
      if (type == "REAL32") {
        const float v = static_cast<float>(number(e["value"], ef + ".value", -3.4e38, 3.4e38, false));
        std::uint32_t bits = 0;
        std::memcpy(&bits, &v, sizeof bits);
        w.value = bits;
      } else {
        const int b = w.size * 8;
        const long long lo = signed_type(type) ? -(1LL << (b - 1)) : 0;
        const long long hi = signed_type(type) ? (1LL << (b - 1)) - 1 : (1LL << b) - 1;
        w.value = integer(e["value"], ef + ".value", lo, hi);
      }
      d.sdo.push_back(w);
    }
  }

  std::vector<PdoConfig> pdos(const YAML::Node& m, const std::string& f, const DriveConfig& d,
                              const canopen::DeviceDescription* desc, bool rpdo) {
    if (!m.IsMap())
      fail(m, f, "expected a mapping: PDO number (1..4) -> {enabled, cob_id, transmission, mapping}");
    std::vector<PdoConfig> out;
    for (const auto& kv : m) {
      const auto number = static_cast<int>(integer(kv.first, f, 1, 4));
      const std::string pf = f + "." + std::to_string(number);
      lines_[pf] = line_of(kv.first);
      const YAML::Node p = kv.second;
      require_map(p, pf, {"enabled", "cob_id", "transmission", "mapping"});
      PdoConfig pc;
      pc.number = number;
      pc.field = pf;
      if (const auto v = p["enabled"]) pc.enabled = boolean(v, pf + ".enabled");
      pc.cob_id = static_cast<std::uint32_t>((rpdo ? 0x200 : 0x180) + 0x100 * (number - 1) + d.node_id);
      if (const auto v = p["cob_id"]; v && !(v.IsScalar() && v.Scalar() == "auto"))
        pc.cob_id = static_cast<std::uint32_t>(integer(v, pf + ".cob_id", 0x181, 0x57F));
      if (const auto v = p["transmission"])
        pc.transmission =
            static_cast<std::uint8_t>(integer(v, pf + ".transmission", rpdo ? 0 : 1, rpdo ? 255 : 240));
      const YAML::Node map = p["mapping"];
      if (pc.enabled && (!map || !map.IsSequence() || map.size() == 0))
        fail(map ? map : p, pf + ".mapping", "expected a non-empty list of {index, sub_index}");
      if (map && map.size() > 8) fail(map, pf + ".mapping", "at most 8 entries");
      int bits = 0;
      for (std::size_t k = 0; map && k < map.size(); ++k) {
        const YAML::Node e = map[k];
        const std::string ef = pf + ".mapping[" + std::to_string(k) + "]";
        require_map(e, ef, {"index", "sub_index", "bits"});
        PdoEntry pe;
        if (!e["index"]) fail(e, ef + ".index", "missing");
        pe.index = static_cast<std::uint16_t>(integer(e["index"], ef + ".index", 0x2000, 0xFFFF));
        if (e["sub_index"])
          pe.subindex = static_cast<std::uint8_t>(integer(e["sub_index"], ef + ".sub_index", 0, 255));
        int b = pe.subindex == 0 ? known_bits(pe.index) : 0;
        if (desc) {
          const canopen::EdsObject* o = desc->find(pe.index, pe.subindex);
          const std::string who =
              "node " + std::to_string(d.node_id) + ": object " + object_id(pe.index, pe.subindex);
          if (!o) fail(e, ef, who + " is not in its EDS " + desc->source);
          if (!o->pdo_mapping)
            fail(e, ef, who + " '" + o->name + "' is not mappable: " + desc->where(*o) + " PDOMapping=0");
          const bool ok = rpdo ? canopen::writable(o->access) : o->access != canopen::EdsAccess::wo;
          if (!ok)
            fail(e, ef,
                 who + " '" + o->name + "' is AccessType=" + canopen::to_string(o->access) + " at " +
                     desc->source + ":" + std::to_string(o->access_line) + ": " +
                     (rpdo ? "an RPDO writes it" : "a TPDO reads it"));
          b = canopen::expedited_size(o->data_type) * 8;
        }
        if (const auto v = e["bits"]) {
          const int given = static_cast<int>(integer(v, ef + ".bits", 8, 32));
          if (b != 0 && given != b) fail(v, ef + ".bits", "the object has " + std::to_string(b) + " bits");
          b = given;
        }
        if (b == 0 || b % 8 != 0)
          fail(e, ef + ".bits", "missing: the object's length (8, 16, 24 or 32 bits)");
        for (const auto& o : pc.mapping)
          if (o.index == pe.index && o.subindex == pe.subindex) fail(e, ef, "mapped twice in the PDO");
        pe.bits = static_cast<std::uint8_t>(b);
        bits += b;
        pc.mapping.push_back(pe);
      }
      if (bits > 64) fail(map, pf + ".mapping", std::to_string(bits) + " bits exceed the 64 of a CAN frame");
      out.push_back(pc);
    }
    return out;
  }

  /// Every drive's SDO plan against its description, with the bus settings of the file.
  void check_plans(const YAML::Node& drives, HalConfig& c) {
    for (std::size_t i = 0; i < c.drives.size(); ++i) {
      const DriveConfig& d = c.drives[i];
      std::string field;
      const std::string why = check_sdo_plan(d, sdo_plan(d, c.canopen), &field);
      if (why.empty()) continue;
      (void)drives;
      throw ConfigError(c.error_prefix(field) + why);
    }
  }

  std::map<std::string, int> lines_;  // lines of the fields read in device()

  /// The document's fields (an exception of yaml-cpp becomes a ConfigError at its position).
  HalConfig parse(const YAML::Node& root) {
    return guard([&] { return parse_fields(root); });
  }

  HalConfig parse_fields(const YAML::Node& root) {
    HalConfig c;
    c.source = source();
    c.field_prefix = prefix();
    if (!prefix().empty())
      c.lines[""] = line_of(root);  // an inline section: errors without a line name its own
    if (!root.IsMap()) {
      if (prefix().empty())
        throw ConfigError(source() + ":1:1: error: expected a mapping with 'backend' and 'drives'");
      fail(root, "", "expected a mapping with 'backend' and 'drives' (or the path of a hardware file)");
    }
    require_map(root, "",
                {"backend", "cart", "canopen", "drive_defaults", "drives", "sensors", "measurements",
                 "master", "defaults", "nodes"});
    // ros2_canopen's bus.yml names: master (canopen), defaults (drive_defaults), nodes (drives).
    for (const auto& [ours, theirs] : {std::pair{"canopen", "master"},
                                       std::pair{"drive_defaults", "defaults"}, std::pair{"drives", "nodes"}})
      if (root[ours] && root[theirs])
        fail(root[theirs], theirs,
             std::string("give either '") + ours + "' or '" + theirs + "' (ros2_canopen's name), not both");
    for (const auto& kv : root) {
      const std::string k = key(kv.first, "");
      c.lines[k] = kv.first.Mark().line + 1;
      if (kv.second.IsMap())
        for (const auto& sub : kv.second) c.lines[k + "." + key(sub.first, k)] = sub.first.Mark().line + 1;
    }
    const auto b = root["backend"];
    if (!b) fail(root, "backend", "missing (sim or socketcan)");
    const std::string kind = text(b, "backend");
    if (kind == "sim")
      c.backend = BackendKind::sim;
    else if (kind == "socketcan")
      c.backend = BackendKind::socketcan;
    else
      fail(b, "backend", "expected 'sim' or 'socketcan'");

    if (const auto s = root["cart"]) {
      require_map(s, "cart", {"wheel_radius", "track"});
      if (const auto v = s["wheel_radius"]) c.cart.wheel_radius = number(v, "cart.wheel_radius", 0, 10);
      if (const auto v = s["track"]) c.cart.track = number(v, "cart.track", 0, 100);
    }
    const std::string sec = root["master"] ? "master" : "canopen";
    if (const auto s = root[sec]) {
      auto& o = c.canopen;
      std::vector<std::string_view> known = {"interface",
                                             "master_node_id",
                                             "sync_period_ms",
                                             "sync_cob_id",
                                             "heartbeat_producer_ms",
                                             "heartbeat_consumer_ms",
                                             "master_heartbeat_ms",
                                             "drive_consumer_ms",
                                             "max_missed_tpdo",
                                             "sdo_timeout_ms",
                                             "sdo_retries",
                                             "enable_timeout_ms",
                                             "stop_timeout_ms",
                                             "on_exit_nmt"};
      if (sec == "master")  // bus.yml's names too
        for (const char* k :
             {"node_id", "sync_period", "heartbeat_producer", "driver", "package", "baudrate"})
          known.push_back(k);
      require_map(s, sec, known);
      for (const char* key : {"driver", "package"})
        if (const auto v = s[key])
          fail(v, sec + "." + key, "a ros2_canopen launch field: tasc loads no driver plugins (remove it)");
      if (const auto v = s["baudrate"])
        fail(v, sec + ".baudrate", "the bit rate is the interface's (ip link set can0 type can bitrate ...)");
      const auto alias = [&](const char* theirs, const char* ours) {
        if (s[theirs] && s[ours])
          fail(s[theirs], sec + "." + theirs,
               std::string("give either '") + ours + "' or '" + theirs + "', not both");
      };
      alias("node_id", "master_node_id");
      alias("sync_period", "sync_period_ms");
      alias("heartbeat_producer", "master_heartbeat_ms");
      if (const auto v = s["interface"]) {
        o.interface = text(v, sec + ".interface");
        if (o.interface.size() >= 16) fail(v, sec + ".interface", "longer than 15 characters (IFNAMSIZ)");
      }
      if (const auto v = s["master_node_id"])
        o.master_node_id = static_cast<int>(integer(v, sec + ".master_node_id", 1, 127));
      if (const auto v = s["node_id"])
        o.master_node_id = static_cast<int>(integer(v, sec + ".node_id", 1, 127));
      if (const auto v = s["sync_period"])  // bus.yml: microseconds
        o.sync_period_s = number(v, sec + ".sync_period", 100, 1e6, false, "us") / 1e6;
      if (const auto v = s["heartbeat_producer"])  // bus.yml: the master's heartbeat, ms
        o.master_heartbeat_ms = static_cast<int>(integer(v, sec + ".heartbeat_producer", 0, 65535));
      if (const auto v = s["sync_period_ms"])
        o.sync_period_s = number(v, sec + ".sync_period_ms", 0.1, 1000, false) / 1000;
      if (const auto v = s["sync_cob_id"])
        o.sync_cob_id = static_cast<std::uint32_t>(integer(v, sec + ".sync_cob_id", 1, 0x7FF));
      const auto ms = [&](const char* key, int& out, int lo) {
        if (const auto v = s[key]) out = static_cast<int>(integer(v, sec + "." + key, lo, 65535));
      };
      ms("heartbeat_producer_ms", o.heartbeat_producer_ms, 1);
      ms("heartbeat_consumer_ms", o.heartbeat_consumer_ms, 1);
      ms("master_heartbeat_ms", o.master_heartbeat_ms, 0);
      ms("drive_consumer_ms", o.drive_consumer_ms, 0);
      ms("sdo_timeout_ms", o.sdo_timeout_ms, 1);
      ms("enable_timeout_ms", o.enable_timeout_ms, 1);
      ms("stop_timeout_ms", o.stop_timeout_ms, 1);
      if (const auto v = s["on_exit_nmt"]) {
        const std::string e = text(v, sec + ".on_exit_nmt");
        if (e == "pre_operational")
          o.on_exit_nmt = ExitNmt::pre_operational;
        else if (e == "stopped")
          o.on_exit_nmt = ExitNmt::stopped;
        else if (e == "reset_communication")
          o.on_exit_nmt = ExitNmt::reset_communication;
        else
          fail(v, sec + ".on_exit_nmt", "expected 'pre_operational', 'stopped' or 'reset_communication'");
      }
      if (const auto v = s["max_missed_tpdo"])
        o.max_missed_tpdo = static_cast<int>(integer(v, sec + ".max_missed_tpdo", 1, 1000));
      if (const auto v = s["sdo_retries"])
        o.sdo_retries = static_cast<int>(integer(v, sec + ".sdo_retries", 0, 100));
      // The master checks the drives' heartbeats once per SYNC period, and sends its own with
      // a SYNC: every heartbeat time is seen with up to one period of jitter.
      const double sync_ms = o.sync_period_s * 1000;
      const auto field = [&](const char* key) {
        const char* theirs = std::string_view(key) == "master_heartbeat_ms" ? "heartbeat_producer" : key;
        return s[key] ? s[key] : s[theirs] ? s[theirs] : s;
      };
      const auto num = [](double v) {
        std::ostringstream b;
        b << v;
        return b.str();
      };
      if (o.heartbeat_consumer_ms <= o.heartbeat_producer_ms + sync_ms)
        fail(field("heartbeat_consumer_ms"), sec + ".heartbeat_consumer_ms",
             "must exceed heartbeat_producer_ms (" + std::to_string(o.heartbeat_producer_ms) +
                 ") plus one SYNC period (" + num(sync_ms) + " ms) of jitter");
      if (o.master_heartbeat_ms > 0) {
        const double cycles = o.master_heartbeat_ms / sync_ms;
        if (cycles < 1 - 1e-6)
          fail(field("master_heartbeat_ms"), sec + ".master_heartbeat_ms",
               std::to_string(o.master_heartbeat_ms) + " ms is shorter than sync_period_ms (" + num(sync_ms) +
                   " ms): the heartbeat goes out with a SYNC; use a multiple of it");
        if (std::abs(cycles - std::round(cycles)) > 1e-6)
          fail(field("master_heartbeat_ms"), sec + ".master_heartbeat_ms",
               std::to_string(o.master_heartbeat_ms) + " ms is not a multiple of sync_period_ms (" +
                   num(sync_ms) + " ms): the heartbeat goes out with a SYNC, so it would come every " +
                   num(std::ceil(cycles) * sync_ms) + " or " + num(std::floor(cycles) * sync_ms) +
                   " ms; use a multiple, e.g. " + num(std::round(cycles) * sync_ms));
      }
      if (o.drive_consumer_ms != 0 && o.master_heartbeat_ms == 0)
        fail(field("drive_consumer_ms"), sec + ".drive_consumer_ms", "needs master_heartbeat_ms > 0");
      if (o.drive_consumer_ms != 0 && o.drive_consumer_ms <= o.master_heartbeat_ms + sync_ms)
        fail(field("drive_consumer_ms"), sec + ".drive_consumer_ms",
             "must exceed master_heartbeat_ms (" + std::to_string(o.master_heartbeat_ms) +
                 ") plus one SYNC period (" + num(sync_ms) + " ms) of jitter, or be 0");
    }

    DriveConfig defaults;
    DriveNodes default_nodes;
    const std::string defaults_name = root["defaults"] ? "defaults" : "drive_defaults";
    if (const auto d = root[defaults_name]) {
      require_map(d, defaults_name,
                  {"encoder_counts", "gear_ratio", "max_velocity", "mode", "torque_gain", "rated_torque",
                   "max_torque", "eds", "dcf", "sdo", "rpdo", "tpdo"});
      drive_fields(d, defaults_name, defaults, true, default_nodes);
    }
    // `drives:` a list, or ros2_canopen's `nodes:` a mapping name -> node.
    const std::string drives_name = root["nodes"] ? "nodes" : "drives";
    const auto drives = root[drives_name];
    if (!drives) fail(root, "drives", "missing");
    std::vector<std::pair<YAML::Node, std::string>> entries;  // the drive, its field
    if (drives_name == "nodes") {
      if (!drives.IsMap() || drives.size() == 0)
        fail(drives, "nodes", "expected a mapping: node name -> node");
      for (const auto& kv : drives) entries.emplace_back(kv.second, "nodes." + name(kv.first, "nodes"));
    } else {
      if (!drives.IsSequence() || drives.size() == 0) fail(drives, "drives", "expected a non-empty list");
      for (std::size_t i = 0; i < drives.size(); ++i)
        entries.emplace_back(drives[i], "drives[" + std::to_string(i) + "]");
    }
    std::set<int> ids;
    std::set<std::uint32_t> cobs;
    std::set<std::string> names;
    for (const auto& [n, f] : entries) {
      require_map(
          n, f,
          {"name",        "coordinate",   "wheel",        "kind",         "node_id",      "encoder_counts",
           "gear_ratio",  "max_velocity", "rpdo1_cob_id", "tpdo1_cob_id", "tpdo2_cob_id", "mode",
           "torque_gain", "rated_torque", "max_torque",   "eds",          "dcf",          "sdo",
           "rpdo",        "tpdo"});
      DriveConfig d = defaults;
      DriveNodes nodes = default_nodes;
      if (drives_name == "nodes" && !n["name"]) d.name = f.substr(6);  // the node's name is its key
      d.line = line_of(n);
      d.field = f;
      c.lines[f] = d.line;
      drive_fields(n, f, d, false, nodes);
      for (const auto& o : c.drives) {
        if (d.kind == DriveKind::joint && o.coordinate == d.coordinate)
          fail(n["coordinate"], f + ".coordinate",
               "coordinate '" + d.coordinate + "' is driven twice (drive '" + o.name + "', line " +
                   std::to_string(o.line) + ")");
        if (d.kind == DriveKind::wheel && o.wheel == d.wheel)
          fail(n["wheel"], f + ".wheel",
               "two " + n["wheel"].Scalar() + " wheels (drive '" + o.name + "', line " +
                   std::to_string(o.line) + ")");
      }
      if (d.name.empty()) d.name = "drive" + std::to_string(d.node_id);
      if (!ids.insert(d.node_id).second) fail(n["node_id"], f + ".node_id", "duplicate node id");
      if (!names.insert(d.name).second)
        fail(n["name"] ? n["name"] : n, f + ".name", "duplicate name '" + d.name + "'");
      for (const auto& layout : {rpdo_layout(d), tpdo_layout(d)})
        for (const auto& p : layout)
          if (p.enabled && !cobs.insert(p.cob_id).second)
            fail(n, f, "COB-ID 0x" + hex(p.cob_id) + " used twice");
      c.drives.push_back(d);
    }
    if (c.wheel_count() != 0 && c.wheel_count() != 2)
      fail(drives, drives_name,
           "a differential-drive cart has exactly 2 wheels (wheel: left, wheel: right), found " +
               std::to_string(c.wheel_count()));
    if (static_cast<int>(c.drives.size()) > kMaxDrives)
      fail(drives, drives_name, "at most " + std::to_string(kMaxDrives) + " drives");
    // The backends' order: the joints as in the file, then the left and the right wheel
    // (the odometry's); the task binds them by coordinate, not by this order.
    std::vector<DriveConfig> ordered;  // (not std::stable_sort: libstdc++'s deprecated get_temporary_buffer)
    for (const WheelSide side : {WheelSide::none, WheelSide::left, WheelSide::right})
      for (const auto& d : c.drives)
        if (d.wheel == side) ordered.push_back(d);
    c.drives = std::move(ordered);
    for (const auto& [k, v] : lines_) c.lines[k] = v;
    check_plans(drives, c);
    if (const auto s = root["sensors"]) sensors(s, c);
    check_sensor_ids(root["sensors"], c);
    if (const auto m = root["measurements"]) measurements(m, c);
    return c;
  }

  static std::string hex(std::uint32_t v) {
    std::ostringstream s;
    s << std::hex << std::uppercase << v;
    return s.str();
  }
};

}  // namespace

HalConfig parse_hal_config(std::string_view text, const std::string& source) {
  Parser p(source);
  return p.parse(p.load(text));
}

HalConfig parse_hal_config(const YAML::Node& root, const std::string& source,
                           const std::string& field_prefix) {
  return Parser(source, field_prefix).parse(root);
}

HalConfig load_hal_config(const std::string& path) {
  return parse_hal_config(read_config_file(path), path);
}

std::string read_config_file(const std::string& path, std::size_t max_bytes) {
  return yaml::read_file(path, "hardware configuration file", max_bytes);
}

}  // namespace tasc::hal
