#include <tasc/hal/canopen/simulated_sensor_node.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace tasc::hal::canopen {

void encode_sensor_value(CanFrame& f, int byte, SensorValueType type, double raw) {
  std::uint32_t u = 0;
  const auto clamp = [&](double lo, double hi) {
    return std::isnan(raw) ? 0.0 : std::clamp(std::round(raw), lo, hi);
  };
  switch (type) {
    case SensorValueType::integer16:
      u = static_cast<std::uint16_t>(static_cast<std::int16_t>(clamp(-32768, 32767)));
      break;
    case SensorValueType::integer32:
      u = static_cast<std::uint32_t>(static_cast<std::int32_t>(clamp(-2147483648.0, 2147483647.0)));
      break;
    case SensorValueType::unsigned16: u = static_cast<std::uint16_t>(clamp(0, 65535)); break;
    case SensorValueType::unsigned32: u = static_cast<std::uint32_t>(clamp(0, 4294967295.0)); break;
    case SensorValueType::real32: u = std::bit_cast<std::uint32_t>(static_cast<float>(raw)); break;
  }
  for (int i = 0; i < size_of(type); ++i)
    f.data[static_cast<std::size_t>(byte + i)] = static_cast<std::uint8_t>(u >> (8 * i));
}

SimulatedSensorNode::SimulatedSensorNode(const SensorConfig& config, const CanopenConfig& bus,
                                         int heartbeat_ms)
    : config_(config),
      bus_(bus),
      heartbeat_ms_(heartbeat_ms),
      values_(config.values.size(), 0.0),
      override_(config.values.size()) {
  for (const auto& v : config_.values)
    if (std::find(cob_ids_.begin(), cob_ids_.end(), v.cob_id) == cob_ids_.end()) cob_ids_.push_back(v.cob_id);
  last_frames_.resize(cob_ids_.size());
}

int SimulatedSensorNode::value_index(std::string_view name) const {
  for (std::size_t k = 0; k < config_.values.size(); ++k)
    if (config_.values[k].name == name) return static_cast<int>(k);
  return -1;
}

bool SimulatedSensorNode::set_value(std::string_view name, double v) {
  const int k = value_index(name);
  if (k < 0) return false;
  set_value(k, v);
  return true;
}

void SimulatedSensorNode::power_on(std::int64_t now_ns, CanBus& out) {
  out.send(encode_heartbeat(static_cast<std::uint8_t>(config_.node_id), NmtState::boot_up));
  nmt_ = NmtState::pre_operational;
  last_heartbeat_ns_ = now_ns;
}

void SimulatedSensorNode::clear_injections() {
  heartbeat_stopped_ = false;
  tpdos_stopped_ = false;
  frozen_ = false;
  for (auto& o : override_) o.reset();
}

void SimulatedSensorNode::emcy(std::uint16_t code, std::uint8_t error_register, CanBus& out) {
  out.send(encode_emcy({static_cast<std::uint8_t>(config_.node_id), code, error_register, {}}));
}

void SimulatedSensorNode::on_frame(const CanFrame& f, std::int64_t now_ns, CanBus& out) {
  if (const auto n = decode_nmt(f)) {
    if (n->node != 0 && n->node != config_.node_id) return;
    switch (n->command) {
      case NmtCommand::start: nmt_ = NmtState::operational; break;
      case NmtCommand::stop: nmt_ = NmtState::stopped; break;
      case NmtCommand::enter_pre_operational: nmt_ = NmtState::pre_operational; break;
      default: power_on(now_ns, out); break;  // reset node / communication
    }
    return;
  }
  if (is_sync(f, bus_.sync_cob_id) && nmt_ == NmtState::operational) on_sync(now_ns, out);
}

void SimulatedSensorNode::on_sync(std::int64_t now_ns, CanBus& out) {
  if (tpdos_stopped_) return;
  if (provider_) provider_(now_ns, std::span<double>(values_));
  if (!(frozen_ && have_frames_)) {
    for (std::size_t c = 0; c < cob_ids_.size(); ++c) {
      CanFrame f;
      f.id = cob_ids_[c];
      f.len = 0;
      for (std::size_t k = 0; k < config_.values.size(); ++k) {
        const SensorValueConfig& v = config_.values[k];
        if (v.cob_id != f.id) continue;
        const double si = override_[k] ? *override_[k] : values_[k];
        encode_sensor_value(f, v.byte, v.type, (si - v.offset) / v.scale);
        f.len = static_cast<std::uint8_t>(std::max<int>(f.len, v.byte + size_of(v.type)));
      }
      last_frames_[c] = f;
    }
    have_frames_ = true;
  }
  for (const auto& f : last_frames_) out.send(f);
  ++tpdos_sent_;
}

void SimulatedSensorNode::tick(std::int64_t now_ns, CanBus& out) {
  const std::int64_t period = static_cast<std::int64_t>(heartbeat_ms_) * 1'000'000;
  if (period > 0 && !heartbeat_stopped_ && now_ns - last_heartbeat_ns_ >= period) {
    out.send(encode_heartbeat(static_cast<std::uint8_t>(config_.node_id), nmt_));
    last_heartbeat_ns_ = now_ns;
  }
}

}  // namespace tasc::hal::canopen
