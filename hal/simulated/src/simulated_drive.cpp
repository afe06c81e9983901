#include <tasc/hal/canopen/simulated_drive.hpp>

#include <cmath>
#include <sstream>

namespace tasc::hal::canopen {

namespace {
constexpr std::int64_t kMs = 1'000'000;
}

SimulatedDrive::SimulatedDrive(const DriveConfig& config, const CanopenConfig& bus)
    : config_(config), bus_(bus) {
  reset_communication();
  od_[key(0x1000, 0)] = {0x00020192, 4, false};  // device type: CiA 402 drive
  od_[key(0x6040, 0)] = {0, 2, true};
  od_[key(0x6041, 0)] = {0, 2, false};
  od_[key(0x6060, 0)] = {0, 1, true};
  od_[key(0x6061, 0)] = {0, 1, false};
  od_[key(0x6064, 0)] = {0, 4, false};
  od_[key(0x606C, 0)] = {0, 4, false};
  od_[key(0x60FF, 0)] = {0, 4, true};
  od_[key(0x607A, 0)] = {0, 4, true};
  od_[key(0x6071, 0)] = {0, 2, true};
  od_[key(0x6076, 0)] = {1000, 4, true};  // motor rated torque, mN m
  od_[key(0x6077, 0)] = {0, 2, false};
  apply_description(false);
}

void SimulatedDrive::apply_description(bool communication_only) {
  const auto* d = config_.description.get();
  if (!d) return;
  if (!communication_only)  // the description is the device: no object it does not list
    for (auto it = od_.begin(); it != od_.end();)
      it = d->find(static_cast<std::uint16_t>(it->first >> 8), static_cast<std::uint8_t>(it->first & 0xFF))
               ? std::next(it)
               : od_.erase(it);
  for (const auto& [k, o] : d->objects()) {
    const int size = expedited_size(o.data_type);
    if (size == 0 || (communication_only && (o.index < 0x1000 || o.index > 0x1FFF))) continue;
    const std::uint32_t mask = size == 4 ? 0xFFFFFFFFu : (1u << (8 * size)) - 1;
    Entry e{static_cast<std::uint32_t>(o.default_value) & mask, static_cast<std::uint8_t>(size),
            writable(o.access)};
    e.is_signed = is_signed(o.data_type);
    e.has_low = o.has_low;
    e.has_high = o.has_high;
    e.low = o.low;
    e.high = o.high;
    od_[key(o.index, o.subindex)] = e;
  }
}

void SimulatedDrive::reset_communication() {
  // Communication objects at their power-on values: PDOs invalid, no heartbeat.
  const auto nid = static_cast<std::uint32_t>(config_.node_id);
  master_seen_ns_ = -1;
  if (config_.description) {  // the description's communication objects at their DefaultValue
    apply_description(true);
    return;
  }
  od_[key(0x1016, 0)] = {1, 1, false};
  od_[key(0x1016, 1)] = {0, 4, true};
  od_[key(0x1017, 0)] = {0, 2, true};
  for (std::uint16_t n = 0; n < 4; ++n)  // RPDO1..4 and TPDO1..4, 8 entries each (CiA 301 COB-IDs)
    for (auto [comm, base] : {std::pair{0x1400, 0x200u}, std::pair{0x1800, 0x180u}}) {
      const auto c = static_cast<std::uint16_t>(comm + n);
      const auto map = static_cast<std::uint16_t>(c + 0x200);
      od_[key(c, 0)] = {2, 1, false};
      od_[key(c, 1)] = {0x80000000u | (base + 0x100u * n + nid), 4, true};
      od_[key(c, 2)] = {0xFF, 1, true};
      od_[key(map, 0)] = {0, 1, true};
      for (std::uint8_t s = 1; s <= 8; ++s) od_[key(map, s)] = {0, 4, true};
    }
}

std::uint32_t SimulatedDrive::od_value(std::uint16_t index, std::uint8_t sub) const {
  const auto it = od_.find(key(index, sub));
  return it == od_.end() ? 0 : it->second.value;
}

void SimulatedDrive::power_on(std::int64_t now_ns, CanBus& out) {
  nmt_ = NmtState::boot_up;
  out.send(encode_heartbeat(static_cast<std::uint8_t>(config_.node_id), NmtState::boot_up));
  nmt_ = NmtState::pre_operational;
  state_ = Cia402State::switch_on_disabled;  // transition 1 after the self test
  last_heartbeat_ns_ = now_ns;
}

void SimulatedDrive::clear_injections() {
  heartbeat_stopped_ = false;
  drop_tpdos_ = 0;
  tpdo_delay_ns_ = 0;
}

void SimulatedDrive::enter_fault(std::uint16_t code, std::int64_t /*now_ns*/, CanBus& out) {
  last_emcy_ = code;
  Emergency e{static_cast<std::uint8_t>(config_.node_id), code, 0x01, {}};  // register bit 0: generic error
  if ((code & 0xFF00) == 0x8100) e.error_register |= 0x10;                  // communication error
  out.send(encode_emcy(e));
  state_ = Cia402State::fault_reaction_active;
  velocity_counts_ = 0;
}

void SimulatedDrive::raise_fault(std::uint16_t code, std::int64_t now_ns, CanBus& out) {
  enter_fault(code, now_ns, out);
}

std::uint32_t SimulatedDrive::sdo_write_check(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                              std::uint8_t size) {
  const auto it = od_.find(key(index, sub));
  if (it == od_.end()) return kSdoAbortNoObject;
  if (!it->second.writable) return kSdoAbortReadOnly;
  if (size != it->second.size) return kSdoAbortLength;
  std::int64_t v = value;
  if (it->second.is_signed && size < 4 && (value >> (8 * size - 1)) != 0) v -= std::int64_t{1} << (8 * size);
  if (it->second.is_signed && size == 4) v = static_cast<std::int32_t>(value);
  if (it->second.has_high && v > it->second.high) return 0x06090031;  // value too high
  if (it->second.has_low && v < it->second.low) return 0x06090032;    // value too low
  const bool comm = (index >= 0x1400 && index <= 0x15FF) || (index >= 0x1800 && index <= 0x19FF);
  const bool map = (index >= 0x1600 && index <= 0x17FF) || (index >= 0x1A00 && index <= 0x1BFF);
  if (index == 0x6060 && value != 8 && value != 9 && value != 10)
    return kSdoAbortValueRange;  // CSP, CSV, CST
  if (map) {
    const auto c = static_cast<std::uint16_t>(index - 0x200);
    if (pdo_enabled(c)) return 0x06010000;  // unsupported access: map only while the PDO is invalid
    if (sub == 0) {
      if (od_.find(key(index, static_cast<std::uint8_t>(value))) == od_.end() && value != 0)
        return kSdoAbortValueRange;
      int bits = 0;
      for (std::uint8_t s = 1; s <= value; ++s) {
        const std::uint32_t e = od_value(index, s);
        const auto obj =
            od_.find(key(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8)));
        if (obj == od_.end() || (e & 0xFF) != obj->second.size * 8u) return 0x06040041;  // cannot be mapped
        bits += static_cast<int>(e & 0xFF);
      }
      if (bits > 64) return 0x06040042;  // mapping exceeds the PDO length
    } else if (od_value(index, 0) != 0) {
      return 0x06010000;
    }
  }
  if (comm && sub == 2 && value > 0xF0 && value != 0xFE && value != 0xFF) return kSdoAbortValueRange;
  return 0;
}

void SimulatedDrive::handle_sdo(const SdoMessage& m, CanBus& out) {
  SdoMessage r{SdoKind::abort, m.node, m.index, m.subindex, 0, 0};
  if (m.kind == SdoKind::upload_request) {
    const auto it = od_.find(key(m.index, m.subindex));
    if (it == od_.end()) {
      r.value = kSdoAbortNoObject;
    } else {
      r.kind = SdoKind::upload_response;
      r.value = it->second.value;
      r.size = it->second.size;
    }
  } else if (m.kind == SdoKind::download_request) {
    r.value = sdo_write_check(m.index, m.subindex, m.value, m.size);
    if (r.value == 0) {
      od_[key(m.index, m.subindex)].value = m.value;
      r.kind = SdoKind::download_response;
    }
  } else {
    return;  // an abort from the client: nothing to answer
  }
  out.send(encode_sdo(r, true));
}

std::optional<CanFrame> SimulatedDrive::pack(std::uint16_t comm, std::uint16_t map) const {
  if (!pdo_enabled(comm)) return std::nullopt;
  CanFrame f;
  f.id = pdo_cob(comm);
  int bit = 0;
  const std::uint32_t n = od_value(map, 0);
  for (std::uint8_t s = 1; s <= n; ++s) {
    const std::uint32_t e = od_value(map, s);
    const int bits = static_cast<int>(e & 0xFF);
    put_le(f, bit / 8, bits / 8,
           od_value(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8)));
    bit += bits;
  }
  f.len = static_cast<std::uint8_t>(bit / 8);
  return f;
}

void SimulatedDrive::unpack_rpdo(const CanFrame& f) {
  for (std::uint16_t comm = 0x1400; comm < 0x1404; ++comm) {
    if (od_.find(key(comm, 1)) == od_.end() || !pdo_enabled(comm) || pdo_cob(comm) != f.id) continue;
    const auto map = static_cast<std::uint16_t>(comm + 0x200);
    int bit = 0;
    const std::uint32_t n = od_value(map, 0);
    for (std::uint8_t s = 1; s <= n; ++s) bit += static_cast<int>(od_value(map, s) & 0xFF);
    if (n == 0 || f.len != bit / 8) return;  // a PDO of the wrong length is ignored
    bit = 0;
    for (std::uint8_t s = 1; s <= n; ++s) {
      const std::uint32_t e = od_value(map, s);
      const int bits = static_cast<int>(e & 0xFF);
      od_[key(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8))].value =
          get_le(f, bit / 8, bits / 8);
      bit += bits;
    }
    pending_controlword_ = static_cast<std::uint16_t>(od_value(0x6040, 0));
    pending_target_ = static_cast<std::int32_t>(od_value(0x60FF, 0));
    pending_position_ = static_cast<std::int32_t>(od_value(0x607A, 0));
    pending_torque_ = static_cast<std::int16_t>(od_value(0x6071, 0));
    rpdo_pending_ = true;
    return;
  }
}

void SimulatedDrive::on_sync(std::int64_t now_ns, CanBus& out) {
  const double dt = last_sync_ns_ < 0 ? 0.0 : static_cast<double>(now_ns - last_sync_ns_) * 1e-9;
  last_sync_ns_ = now_ns;
  position_counts_ += velocity_counts_ * dt;  // the velocity held over the last period
  if (state_ == Cia402State::fault_reaction_active) state_ = Cia402State::fault;  // 14: reaction done
  if (rpdo_pending_) {  // synchronous RPDO: takes effect at this SYNC
    const Cia402Command c = command_from_controlword(pending_controlword_, controlword_);
    controlword_ = pending_controlword_;
    const Cia402State before = state_;
    state_ = drive_transition(state_, c, velocity_counts_ == 0.0);
    if (before == Cia402State::fault && state_ != before) {  // fault reset: EMCY "error reset"
      last_emcy_ = 0;
      out.send(encode_emcy({static_cast<std::uint8_t>(config_.node_id), 0, 0, {}}));
    }
    rpdo_pending_ = false;
  }
  if (state_ == Cia402State::quick_stop_active) {
    // On the quick-stop ramp (an ideal drive stops at once); transition 12 at standstill.
    const double step = quick_stop_decel_ * config_.counts_per_rad() * dt;
    if (quick_stop_decel_ <= 0 || std::abs(velocity_counts_) <= step)
      velocity_counts_ = 0;
    else
      velocity_counts_ -= velocity_counts_ > 0 ? step : -step;
    if (velocity_counts_ == 0) state_ = drive_transition(state_, Cia402Command::none, true);
  } else if (state_ == Cia402State::operation_enabled && mode() == 9) {
    velocity_counts_ = pending_target_;
  } else if (state_ == Cia402State::operation_enabled && mode() == 8) {
    // Reached at the next SYNC: the velocity over the coming period (int32 wrap-around).
    const auto here = static_cast<std::uint32_t>(static_cast<std::int64_t>(std::llround(position_counts_)));
    const auto step = static_cast<std::int32_t>(static_cast<std::uint32_t>(pending_position_) - here);
    velocity_counts_ = static_cast<double>(step) / bus_.sync_period_s;
  } else if (state_ == Cia402State::operation_enabled && mode() == 10) {
    const double torque = pending_torque_ * 1e-3 * static_cast<double>(od_value(0x6076, 0)) * 1e-3;  // N m
    velocity_counts_ += torque / inertia_ * config_.counts_per_rad() * dt;
    od_[key(0x6077, 0)].value = static_cast<std::uint16_t>(pending_torque_);
  } else {
    velocity_counts_ = 0;
  }
  const double wrapped = std::fmod(std::round(position_counts_), 4294967296.0);
  od_[key(0x6041, 0)].value = statusword_for(state_);
  od_[key(0x6064, 0)].value = static_cast<std::uint32_t>(static_cast<std::int64_t>(wrapped));
  od_[key(0x606C, 0)].value =
      static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(velocity_counts_)));
  od_[key(0x6061, 0)].value = od_value(0x6060, 0);
  if (nmt_ != NmtState::operational) return;
  if (drop_tpdos_ != 0) {
    if (drop_tpdos_ > 0) --drop_tpdos_;
    return;
  }
  for (std::uint16_t comm = 0x1800; comm < 0x1804; ++comm)
    if (const auto f = od_.count(key(comm, 1)) ? pack(comm, static_cast<std::uint16_t>(comm + 0x200))
                                               : std::optional<CanFrame>{}) {
      if (tpdo_delay_ns_ > 0)
        delayed_.emplace_back(now_ns + tpdo_delay_ns_, *f);
      else
        out.send(*f);
    }
}

void SimulatedDrive::on_frame(const CanFrame& f, std::int64_t now_ns, CanBus& out) {
  if (f.error || f.rtr) return;
  const auto nid = static_cast<std::uint8_t>(config_.node_id);
  if (const auto n = decode_nmt(f)) {
    if (n->node != 0 && n->node != nid) return;
    switch (n->command) {
      case NmtCommand::start: nmt_ = NmtState::operational; break;
      case NmtCommand::stop: nmt_ = NmtState::stopped; break;
      case NmtCommand::enter_pre_operational: nmt_ = NmtState::pre_operational; break;
      case NmtCommand::reset_node:
      case NmtCommand::reset_communication:
        reset_communication();
        delayed_.clear();
        power_on(now_ns, out);
        break;
    }
    return;
  }
  if (nmt_ == NmtState::stopped) return;  // only NMT while stopped
  if (is_sync(f, bus_.sync_cob_id)) {
    on_sync(now_ns, out);
    return;
  }
  if (const auto m = decode_sdo(f, false); m && m->node == nid) {
    handle_sdo(*m, out);
    return;
  }
  const std::uint32_t master = od_value(0x1016, 1);
  if (master != 0 && f.id == kHeartbeatBase + ((master >> 16) & 0x7F) && f.len == 1) {
    master_seen_ns_ = now_ns;
    return;
  }
  if (nmt_ == NmtState::operational) unpack_rpdo(f);
}

void SimulatedDrive::tick(std::int64_t now_ns, CanBus& out) {
  const auto period = static_cast<std::int64_t>(od_value(0x1017, 0)) * kMs;
  if (period > 0 && !heartbeat_stopped_ && now_ns - last_heartbeat_ns_ >= period) {
    out.send(encode_heartbeat(static_cast<std::uint8_t>(config_.node_id), nmt_));
    last_heartbeat_ns_ = now_ns;
  }
  const std::uint32_t consumer = od_value(0x1016, 1);
  const auto timeout = static_cast<std::int64_t>(consumer & 0xFFFF) * kMs;
  if (timeout > 0 && master_seen_ns_ >= 0 && now_ns - master_seen_ns_ > timeout) {
    master_seen_ns_ = -1;  // one EMCY per loss; armed again by the next master heartbeat
    if (state_ != Cia402State::fault && state_ != Cia402State::fault_reaction_active)
      enter_fault(0x8130, now_ns, out);  // life guard / heartbeat error
  }
  while (!delayed_.empty() && delayed_.front().first <= now_ns) {
    out.send(delayed_.front().second);
    delayed_.pop_front();
  }
}

SimulatedDriveSet::SimulatedDriveSet(const HalConfig& config, CanBus& bus) : bus_(bus) {
  for (const auto& d : config.drives) drives_.emplace_back(d, config.canopen);
  for (const auto& s : config.sensors)
    if (s.kind == SensorKind::canopen)
      sensors_.emplace_back(s, config.canopen, config.canopen.heartbeat_producer_ms);
}

void SimulatedDriveSet::power_on(std::int64_t now_ns) {
  for (auto& d : drives_) d.power_on(now_ns, bus_);
  for (auto& s : sensors_) s.power_on(now_ns, bus_);
}

void SimulatedDriveSet::process(std::int64_t now_ns) {
  CanFrame f;
  while (bus_.receive(f)) {
    for (auto& d : drives_) d.on_frame(f, now_ns, bus_);
    for (auto& s : sensors_) s.on_frame(f, now_ns, bus_);
  }
  for (auto& d : drives_) d.tick(now_ns, bus_);
  for (auto& s : sensors_) s.tick(now_ns, bus_);
}

namespace {
/// The EMCY error code of a `fault N CODE` command; "" or the error message.
std::string error_code(std::istream& in, const char* example, std::uint16_t& out) {
  std::string code;
  if (!(in >> code)) return std::string("'fault' needs an error code, e.g. ") + example;
  unsigned long v = 0;
  try {
    v = std::stoul(code, nullptr, 0);
  } catch (...) {
    return "bad error code '" + code + "'";
  }
  if (v == 0 || v > 0xFFFF) return "error code '" + code + "' not in 0x0001..0xFFFF";
  out = static_cast<std::uint16_t>(v);
  return "";
}
}  // namespace

SimulatedSensorNode* SimulatedDriveSet::sensor_by_node(int node) {
  for (auto& s : sensors_)
    if (s.node() == node) return &s;
  return nullptr;
}

SimulatedSensorNode* SimulatedDriveSet::sensor_by_name(std::string_view name) {
  for (auto& s : sensors_)
    if (s.name() == name) return &s;
  return nullptr;
}

std::string SimulatedDriveSet::sensor_command(SimulatedSensorNode& s, const std::string& verb,
                                              std::istream& in) {
  if (verb == "clear") {
    s.clear_injections();
  } else if (verb == "heartbeat-stop") {
    s.stop_heartbeat(true);
  } else if (verb == "freeze") {
    s.freeze(true);
  } else if (verb == "tpdo-drop") {
    s.stop_tpdos(true);
  } else if (verb == "fault") {
    std::uint16_t code = 0;
    if (auto e = error_code(in, "fault 20 0x5000", code); !e.empty()) return e;
    s.emcy(code, 0x01, bus_);
  } else if (verb == "value") {
    std::string name;
    double v = 0;
    if (!(in >> name >> v)) return "'value' needs a value name and a number, e.g. value 20 fz 1e6";
    const int k = s.value_index(name);
    if (k < 0) return "sensor '" + s.name() + "' has no value '" + name + "'";
    s.override_value(k, v);
  } else {
    return "unknown command '" + verb + "' for sensor node " + std::to_string(s.node()) +
           " (heartbeat-stop N, fault N CODE, freeze N, tpdo-drop N, value N NAME VALUE, clear [N])";
  }
  return "";
}

SimulatedDrive* SimulatedDriveSet::by_node(int node) {
  for (auto& d : drives_)
    if (d.node() == node) return &d;
  return nullptr;
}

std::string SimulatedDriveSet::command(const std::string& line, std::int64_t now_ns) {
  std::istringstream in(line);
  std::string verb;
  in >> verb;
  if (verb.empty()) return "empty command";
  if (verb == "bus-off") {
    bus_.send(encode_bus_off_error_frame());
    return "";
  }
  long node = -1;
  if (verb == "clear") {
    if (!(in >> node)) {
      for (auto& d : drives_) d.clear_injections();
      for (auto& s : sensors_) s.clear_injections();
      return "";
    }
  } else if (!(in >> node)) {
    return "'" + verb + "' needs a node id";
  }
  if (SimulatedSensorNode* s = sensor_by_node(static_cast<int>(node))) return sensor_command(*s, verb, in);
  SimulatedDrive* d = by_node(static_cast<int>(node));
  if (!d) return "no drive with node id " + std::to_string(node);
  if (verb == "clear") {
    d->clear_injections();
  } else if (verb == "heartbeat-stop") {
    d->stop_heartbeat(true);
  } else if (verb == "fault") {
    std::uint16_t code = 0;
    if (auto e = error_code(in, "fault 3 0x2310", code); !e.empty()) return e;
    d->raise_fault(code, now_ns, bus_);
  } else if (verb == "tpdo-drop") {
    long count = -1;
    if (!(in >> count)) count = -1;
    d->drop_tpdos(static_cast<int>(count));
  } else if (verb == "tpdo-delay") {
    double delay_ms = 0;
    if (!(in >> delay_ms) || !(delay_ms >= 0)) return "'tpdo-delay' needs a delay in ms";
    d->delay_tpdos(static_cast<std::int64_t>(delay_ms * 1e6));
  } else {
    return "unknown command '" + verb +
           "' (heartbeat-stop N, fault N CODE, tpdo-drop N [COUNT], tpdo-delay N MS, bus-off, clear [N])";
  }
  return "";
}

}  // namespace tasc::hal::canopen
