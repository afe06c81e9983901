// A simulated CANopen sensor node (an F/T sensor, a laser distance sensor, an analog-input
// module) on a CAN bus, for tasc-simcart, the HIL client and the tests: NMT (boot-up,
// pre-operational, operational, stopped, resets), a heartbeat producer, and on every SYNC
// while operational one TPDO per COB-ID of its configuration carrying its values, encoded the
// way the master decodes them (raw = (value - offset) / scale, CiA 301 little-endian). The
// values come from outside (the simulated world computes them from the drives' positions):
// set_value(), or a provider called on every SYNC. Fault injection: heartbeat loss, a
// frozen value (the last frame again and again), an out-of-range value, EMCY. Pure: frames
// and time in, frames out. Not part of the production hal library (tasc::hal_simulated).
#pragma once

#include <tasc/hal/canopen/can_bus.hpp>
#include <tasc/hal/canopen/protocol.hpp>
#include <tasc/hal/hal_config.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tasc::hal::canopen {

/// The frame bytes of a value as a sensor node sends it (clamped to the type's range,
/// rounded for the integer types).
void encode_sensor_value(CanFrame& f, int byte, SensorValueType type, double raw);

class SimulatedSensorNode {
 public:
  /// heartbeat_ms: the node's heartbeat producer time (0: none).
  SimulatedSensorNode(const SensorConfig& config, const CanopenConfig& bus, int heartbeat_ms);

  void power_on(std::int64_t now_ns, CanBus& out);
  void on_frame(const CanFrame& f, std::int64_t now_ns, CanBus& out);
  void tick(std::int64_t now_ns, CanBus& out);

  /// The value (SI, before scale and offset are undone) sent from the next SYNC on.
  void set_value(int k, double v) { values_[static_cast<std::size_t>(k)] = v; }
  bool set_value(std::string_view name, double v);
  double value(int k) const { return values_[static_cast<std::size_t>(k)]; }
  /// Called on every SYNC before the TPDOs are packed: fills the values (one per value).
  using Provider = std::function<void(std::int64_t now_ns, std::span<double> values)>;
  void set_provider(Provider p) { provider_ = std::move(p); }

  // ----- fault injection -----
  void stop_heartbeat(bool stop) { heartbeat_stopped_ = stop; }
  /// No TPDOs (a silent node whose heartbeat may go on).
  void stop_tpdos(bool stop) { tpdos_stopped_ = stop; }
  /// The TPDOs repeat the frames of this moment from now on (a stuck sensor).
  void freeze(bool f) { frozen_ = f; }
  /// Value k is sent as this (e.g. outside its range) instead of the provided one.
  void override_value(int k, std::optional<double> v) { override_[static_cast<std::size_t>(k)] = v; }
  void emcy(std::uint16_t code, std::uint8_t error_register, CanBus& out);
  void clear_injections();

  int node() const { return config_.node_id; }
  const std::string& name() const { return config_.name; }
  NmtState nmt() const { return nmt_; }
  int tpdos_sent() const { return tpdos_sent_; }
  int value_index(std::string_view name) const;

 private:
  void on_sync(std::int64_t now_ns, CanBus& out);
  SensorConfig config_;
  CanopenConfig bus_;
  int heartbeat_ms_;
  NmtState nmt_ = NmtState::boot_up;
  std::vector<double> values_;
  std::vector<std::optional<double>> override_;
  std::vector<std::uint32_t> cob_ids_;
  std::vector<CanFrame> last_frames_;  // per COB-ID, for freeze()
  Provider provider_;
  std::int64_t last_heartbeat_ns_ = 0;
  bool heartbeat_stopped_ = false, tpdos_stopped_ = false, frozen_ = false, have_frames_ = false;
  int tpdos_sent_ = 0;
};

}  // namespace tasc::hal::canopen
