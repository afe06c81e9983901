// The DDS face of a running loop (loop::LoopTelemetry): publishes every cycle's state,
// the low-rate diagnostics (with each measurement's valid fraction and largest age since the
// previous sample, and the DDS measurement inputs' counters) and a sensor_msgs/JointState
// view; reads commands when enabled.
//
// Threads: state() runs on the loop's logging thread and only copies into this bridge's
// own lock-free ring (full: dropped and counted, never waits). A publisher thread drains
// that ring and does every DDS call (dds_write allocates and, reliable, may block), takes
// commands, validates them, hands accepted ones to the cycle through the command ring and
// replies once the cycle reports them applied. Nothing here runs on the real-time thread.
#pragma once

#include <tasc/loop/telemetry.hpp>

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "command_validation.hpp"
#include "measurement.hpp"
#include "participant.hpp"

namespace tasc::dds {

struct BridgeSettings {
  NetworkSettings network;
  bool commands = false;  // read rt/<ns>/command (off by default: an explicit setting)
  CommandLimits limits;
  std::size_t ring_capacity = 1024;  // states between the logging thread and the publisher (~4.4 KB each)
  double diagnostics_period = 0.5;   // s between diagnostics (and on every change)
  /// Measurement inputs whose counters go into the diagnostics (not owned: they outlive the bridge).
  std::vector<const DdsMeasurementInput*> measurement_inputs;
  /// More of them, which come and go with the hardware that owns them (`tasc run`): the ones in
  /// the registry when a diagnostics sample is made (after measurement_inputs).
  std::shared_ptr<const MeasurementInputRegistry> input_registry;
};

struct BridgeStats {
  std::uint64_t states_published = 0, states_dropped = 0, joint_states_published = 0;
  /// State / joint-state writes that timed out (Cyclone throttled the reliable writer for a reader
  /// that does not acknowledge, past kStateMaxBlocking): not sent, on the publisher thread.
  std::uint64_t states_timed_out = 0, joint_states_timed_out = 0;
  std::uint64_t diagnostics_published = 0, commands_accepted = 0, commands_rejected = 0;
};

class DdsBridge final : public loop::LoopTelemetry {
 public:
  /// Creates the participant and every endpoint (discovery starts before the run).
  explicit DdsBridge(const BridgeSettings& s);
  ~DdsBridge() override;
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;

  void begin(const loop::LoopLayout& layout) override;
  void state(const loop::LoopState& s) override;
  void end(const realtime::RunnerReport& report) override;
  realtime::SpscRing<loop::LoopCommand>* commands() noexcept override;
  realtime::SpscRing<loop::LoopCommandApplied>* applied() noexcept override;

  /// Counters (after end(), final).
  BridgeStats stats() const;
  /// The publisher thread's failure, if it failed ("" otherwise).
  std::string error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tasc::dds
