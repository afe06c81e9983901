// A CANopen sensor node (an F/T sensor, an analog-input module in the style of CiA 401/404,
// a laser distance sensor with a CANopen interface) as a MeasurementSource: its values are
// decoded from its TPDOs (per value the COB-ID, byte offset, CiA 301 type, scale, offset and
// valid range of the configuration), stamped with the time the master read the frame. It is
// supervised like a drive: NMT start with the drives (the master's broadcast), a heartbeat
// consumer, EMCY; its loss (no heartbeat within heartbeat_consumer_ms, a heartbeat that is not
// "operational" after start, an EMCY with a non-zero code) makes its values invalid until it
// recovers (on_loss: invalid) or is a fault that stops the drives (on_loss: fault); a value
// outside [min, max] likewise per on_out_of_range; a REAL32 NaN or infinity is invalid; a raw
// value unchanged for freeze_ms is invalid (a stuck sensor).
//
// The CANopen master owns the nodes of its configuration and routes their frames to them in
// its read(); the backend adds them to itself as sources. Everything is allocated in the
// constructor; on_frame(), supervise() and sample() never allocate, lock or block.
#pragma once

#include <tasc/hal/canopen/can_frame.hpp>
#include <tasc/hal/canopen/protocol.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/measurement.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tasc::hal::canopen {

/// The raw value of a sensor value in a frame (CiA 301 little-endian), as a double; nullopt if
/// the frame is too short for it.
std::optional<double> decode_sensor_value(const CanFrame& f, int byte, SensorValueType type);
/// The raw bits of the value (for the freeze check: a value that does not change at all).
std::uint32_t raw_sensor_bits(const CanFrame& f, int byte, SensorValueType type);

class SensorNode : public MeasurementSource {
 public:
  SensorNode(const SensorConfig& config, const CanopenConfig& bus);

  std::string_view name() const override { return config_.name; }
  int value_count() const override { return static_cast<int>(config_.values.size()); }
  std::string_view value_name(int k) const override {
    return config_.values[static_cast<std::size_t>(k)].name;
  }
  void sample(std::int64_t now_ns, std::span<MeasurementReading> out) override;
  bool faulted() const override { return fault_[0] != '\0'; }
  const char* fault_text() const override { return fault_.data(); }

  int node_id() const { return config_.node_id; }
  const SensorConfig& config() const { return config_; }
  /// The master's start (NMT start): supervision armed, the heartbeat due within its time.
  void start_supervision(std::int64_t now_ns);
  /// The master's stop or configure: supervision off, the fault cleared.
  void stop_supervision();
  /// A frame of this node (a TPDO of one of its values, its heartbeat, its EMCY): true if
  /// it was one.
  bool on_frame(const CanFrame& f, std::int64_t now_ns);
  /// Once per master read(): the heartbeat consumer.
  void supervise(std::int64_t now_ns);

  /// Why its values are invalid now (for diagnostics): "", "heartbeat lost", "EMCY 0x..",
  /// "NMT state ..".
  const char* loss_text() const { return loss_.data(); }
  bool lost() const { return loss_[0] != '\0'; }

 private:
  struct Value {
    double value = 0;
    std::int64_t stamp_ns = 0, changed_ns = 0;
    std::uint32_t raw = 0;
    bool received = false, decoded = false;
  };
  void lose(std::int64_t now_ns, const char* what);  // on_loss
  void set_fault(const char* what);
  SensorConfig config_;
  CanopenConfig bus_;
  std::vector<Value> values_;
  std::vector<std::uint32_t> cob_ids_;  // distinct, for on_frame
  bool supervising_ = false;
  std::int64_t started_ns_ = 0, last_heartbeat_ns_ = 0;
  bool heartbeat_lost_ = false, emcy_active_ = false, nmt_bad_ = false;
  std::array<char, 96> loss_{};
  std::array<char, 160> fault_{};
};

}  // namespace tasc::hal::canopen
