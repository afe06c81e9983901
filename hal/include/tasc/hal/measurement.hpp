// Measurements at the hardware boundary: every sensor value a task uses (force/torque,
// camera features, laser range, ...) comes through a MeasurementSource owned by the
// hardware, not from inside the kernel's process. A source produces named values
// ("fz", "u0", ...); the hal configuration binds them to the task's measurements by
// name ("a.force_z" <- sensor "ft", value "fz"), never by order. Sources:
//   - CANopen sensor nodes (values decoded from TPDOs, hal/src/canopen/sensor_node.cpp),
//   - DDS input from another process, e.g. a vision process (bindings/dds),
//   - the simulated world (kernel/sim), injected into the `sim` backend,
// and the set stays open (UDP, EtherCAT, ...): anything that implements the interface.
//
// Every reading carries its capture time on the hardware's clock (the `now` that
// RobotHardware::read() gets: CLOCK_MONOTONIC for a bus, the simulation's time for the
// `sim` backend). RobotHardware::read() samples every source after the drives and marks a
// bound reading invalid when it is older than the binding's max age.
//
// hal knows no task math: a source that needs it (the simulated world) is written outside
// hal and injected.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace tasc::hal {

/// At most this many bound measurements per hardware, values per source, sources.
constexpr int kMaxMeasurements = 64;
constexpr int kMaxSourceValues = 64;
constexpr int kMaxSources = 16;

struct MeasurementReading {
  double value = 0;           // SI units (after the source's scale and offset)
  std::int64_t stamp_ns = 0;  // capture time on the hardware's clock
  bool valid = false;         // the source's own verdict (in range, in view, node alive)
};

/// A producer of named measurement values. Not thread-safe unless it says so: the
/// hardware calls start()/stop() from its lifecycle and sample() from the cycle thread.
class MeasurementSource {
 public:
  virtual ~MeasurementSource() = default;
  /// The sensor's name in the hal configuration ("ft", "camera", "world").
  virtual std::string_view name() const = 0;
  /// Its values, by name (configuration time, not real-time).
  virtual int value_count() const = 0;
  virtual std::string_view value_name(int k) const = 0;
  /// With the hardware's activate() / deactivate() (not real-time). False with `error` set
  /// if the source cannot deliver (a node that does not answer, a topic that cannot be
  /// created): the hardware does not start.
  virtual bool start(std::string& /*error*/) { return true; }
  virtual void stop() {}
  /// Real-time, inside RobotHardware::read() after the drives were read: the latest reading
  /// of every value, out.size() == value_count(). No allocation, lock or blocking.
  virtual void sample(std::int64_t now_ns, std::span<MeasurementReading> out) = 0;
  /// True if the source has raised a fault that must stop the drives (a node whose loss
  /// is configured as a fault); the text names the sensor and what happened.
  virtual bool faulted() const { return false; }
  virtual const char* fault_text() const { return ""; }
};

}  // namespace tasc::hal
