#include <tasc/hal/canopen/sensor_node.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace tasc::hal::canopen {

std::uint32_t raw_sensor_bits(const CanFrame& f, int byte, SensorValueType type) {
  std::uint32_t v = 0;
  for (int i = size_of(type) - 1; i >= 0; --i) v = (v << 8) | f.data[static_cast<std::size_t>(byte + i)];
  return v;
}

std::optional<double> decode_sensor_value(const CanFrame& f, int byte, SensorValueType type) {
  if (byte < 0 || byte + size_of(type) > f.len) return std::nullopt;
  const std::uint32_t u = raw_sensor_bits(f, byte, type);
  switch (type) {
    case SensorValueType::integer16: return static_cast<double>(static_cast<std::int16_t>(u));
    case SensorValueType::integer32: return static_cast<double>(static_cast<std::int32_t>(u));
    case SensorValueType::unsigned16:
    case SensorValueType::unsigned32: return static_cast<double>(u);
    case SensorValueType::real32: return static_cast<double>(std::bit_cast<float>(u));
  }
  return std::nullopt;
}

namespace {
constexpr std::int64_t ms(double v) {
  return static_cast<std::int64_t>(v * 1e6);
}
}  // namespace

SensorNode::SensorNode(const SensorConfig& config, const CanopenConfig& bus)
    : config_(config), bus_(bus), values_(config.values.size()) {
  for (const auto& v : config_.values)
    if (std::find(cob_ids_.begin(), cob_ids_.end(), v.cob_id) == cob_ids_.end()) cob_ids_.push_back(v.cob_id);
}

void SensorNode::start_supervision(std::int64_t now_ns) {
  supervising_ = true;
  started_ns_ = now_ns;
  last_heartbeat_ns_ = now_ns;  // the first heartbeat is due within the consumer time
  heartbeat_lost_ = emcy_active_ = nmt_bad_ = false;
  loss_[0] = '\0';
  fault_[0] = '\0';
}

void SensorNode::stop_supervision() {
  supervising_ = false;
  fault_[0] = '\0';
}

void SensorNode::set_fault(const char* what) {
  if (fault_[0] == '\0')
    std::snprintf(fault_.data(), fault_.size(), "CANopen sensor node %d: %s", config_.node_id, what);
}

void SensorNode::lose(std::int64_t /*now_ns*/, const char* what) {
  if (loss_[0] == '\0') std::snprintf(loss_.data(), loss_.size(), "%s", what);
  if (supervising_ && config_.on_loss == SensorReaction::fault) set_fault(what);
}

bool SensorNode::on_frame(const CanFrame& f, std::int64_t now_ns) {
  if (f.rtr || f.error || f.len > 8) return false;
  const std::uint32_t id = f.id & 0x7FF;
  const auto node = static_cast<std::uint32_t>(config_.node_id);
  if (std::find(cob_ids_.begin(), cob_ids_.end(), id) != cob_ids_.end()) {
    for (std::size_t k = 0; k < values_.size(); ++k) {
      const SensorValueConfig& c = config_.values[k];
      if (c.cob_id != id) continue;
      Value& v = values_[k];
      const auto raw = decode_sensor_value(f, c.byte, c.type);
      v.stamp_ns = now_ns;
      v.decoded = raw.has_value();
      if (!raw) continue;  // a frame too short for it: invalid until a full one comes
      const std::uint32_t bits = raw_sensor_bits(f, c.byte, c.type);
      if (!v.received || bits != v.raw) v.changed_ns = now_ns;
      v.raw = bits;
      v.received = true;
      v.value = *raw * c.scale + c.offset;
    }
    return true;
  }
  if (id == 0x700 + node) {
    const auto h = decode_heartbeat(f);
    if (!h) return true;
    last_heartbeat_ns_ = now_ns;
    if (heartbeat_lost_) {
      heartbeat_lost_ = false;
      if (!emcy_active_ && !nmt_bad_) loss_[0] = '\0';
    }
    // Heartbeats sent before the NMT start was processed are forgiven for one consumer time.
    const bool grace = now_ns - started_ns_ <= ms(config_.heartbeat_consumer_ms);
    // (Without a consumer time the node is not supervised: its NMT state is not judged either.)
    const bool bad = supervising_ && config_.heartbeat_consumer_ms > 0 && h->state != NmtState::operational &&
                     (h->state == NmtState::boot_up || !grace);
    if (bad && !nmt_bad_) {
      nmt_bad_ = true;
      char b[64];
      std::snprintf(b, sizeof b, "NMT state 0x%02X (not operational)", static_cast<unsigned>(h->state));
      lose(now_ns, b);
    } else if (!bad && h->state == NmtState::operational && nmt_bad_) {
      nmt_bad_ = false;
      if (!emcy_active_ && !heartbeat_lost_) loss_[0] = '\0';
    }
    return true;
  }
  if (id == 0x80 + node) {
    const auto e = decode_emcy(f);
    if (!e) return true;
    if (e->error_code == 0) {  // error reset: the node is well again
      emcy_active_ = false;
      if (!heartbeat_lost_ && !nmt_bad_) loss_[0] = '\0';
    } else if (supervising_) {
      emcy_active_ = true;
      char b[64];
      std::snprintf(b, sizeof b, "EMCY 0x%04X, error register 0x%02X", static_cast<unsigned>(e->error_code),
                    static_cast<unsigned>(e->error_register));
      loss_[0] = '\0';
      lose(now_ns, b);
    }
    return true;
  }
  return false;
}

void SensorNode::supervise(std::int64_t now_ns) {
  if (!supervising_ || config_.heartbeat_consumer_ms <= 0 || heartbeat_lost_) return;
  if (now_ns - last_heartbeat_ns_ > ms(config_.heartbeat_consumer_ms)) {
    heartbeat_lost_ = true;
    char b[64];
    std::snprintf(b, sizeof b, "heartbeat lost (none for %d ms)", config_.heartbeat_consumer_ms);
    lose(now_ns, b);
  }
}

void SensorNode::sample(std::int64_t now_ns, std::span<MeasurementReading> out) {
  const bool alive = !heartbeat_lost_ && !emcy_active_ && !nmt_bad_;
  for (std::size_t k = 0; k < values_.size() && k < out.size(); ++k) {
    const SensorValueConfig& c = config_.values[k];
    const Value& v = values_[k];
    MeasurementReading r{v.value, v.stamp_ns, alive && v.received && v.decoded};
    if (r.valid && !std::isfinite(v.value)) r.valid = false;  // REAL32 NaN / inf
    if (r.valid && c.freeze_ms > 0 && now_ns - v.changed_ns > ms(c.freeze_ms)) r.valid = false;
    if (r.valid && (v.value < c.min || v.value > c.max)) {
      r.valid = false;
      if (supervising_ && config_.on_out_of_range == SensorReaction::fault) {
        char b[128];
        std::snprintf(b, sizeof b, "value '%s' = %g outside [%g, %g]", c.name.c_str(), v.value, c.min, c.max);
        set_fault(b);
      }
    }
    out[k] = r;
  }
}

}  // namespace tasc::hal::canopen
