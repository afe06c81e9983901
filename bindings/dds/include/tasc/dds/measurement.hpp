// Measurements produced by another process, over DDS (docs/dds.md, "Measurement input"):
// a vision process's image features first, but any named values.
//
//   DdsMeasurementInput      a hal::MeasurementSource: subscribes to rt/<ns>/measurements/<sensor>
//                            on Cyclone's receive thread (a listener), checks every sample and
//                            hands the newest accepted one to the cycle through a wait-free
//                            triple buffer; sample() on the cycle thread copies it, nothing more.
//   DdsMeasurementPublisher  the other side: publishes one frame per call with the capture stamp
//                            the caller gives (a tool publishes at its frame rate and latency).
//
// Clock: stamps are CLOCK_MONOTONIC of the sender's host. Sender and receiver must share that
// clock: the same host, or hosts whose CLOCK_MONOTONIC is synchronised (PTP, phc2sys). The input
// compares stamps with its own CLOCK_MONOTONIC only to reject stamps from the future; the
// hardware judges a reading's age against the `now` of RobotHardware::read(), so the input
// belongs to a hardware whose clock is CLOCK_MONOTONIC (the bus backends).
#pragma once

#include <tasc/hal/measurement.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "participant.hpp"

namespace tasc::dds {

/// One measurement stream: who sends it, on which topic, which values it carries.
struct MeasurementStream {
  NetworkSettings network;          // domain id, interface / Cyclone config, namespace (rt/<ns>/...)
  std::string sensor;               // the sensor's name in the hal configuration ("camera")
  std::string topic;                // ROS 2 topic under the namespace; "" -> "measurements/<sensor>"
  std::vector<std::string> values;  // the value names, in the order of sample() ("u0", "v0", ...)
};

/// The DDS topic name of `s` (rt/<ns>/<topic>). Throws std::invalid_argument naming the field
/// when `s` is not a valid stream (sensor or value names empty, duplicate, too many, ...).
std::string measurement_topic(const MeasurementStream& s);

/// Why a sample was rejected (the counters of MeasurementInputStats::rejected).
enum class MeasurementRejection : int {
  wrong_source,     // `source` is not the configured sensor
  too_many_values,  // more than hal::kMaxSourceValues values
  unknown_name,     // a value name that is not configured
  duplicate_name,   // a value name twice in one sample
  not_finite,       // a valid value that is NaN or infinite
  stamp_missing,    // stamp_ns <= 0
  stamp_future,     // stamp_ns later than the receiver's CLOCK_MONOTONIC + max_future_ns
  stamp_older,      // stamp_ns earlier than the newest accepted sample's
};
inline constexpr int kMeasurementRejections = 8;
/// "wrong_source", "too_many_values", ...
const char* to_string(MeasurementRejection r) noexcept;

struct MeasurementInputStats {
  std::uint64_t received = 0;                                    // samples taken from the reader
  std::uint64_t accepted = 0;                                    // handed to the cycle
  std::array<std::uint64_t, kMeasurementRejections> rejected{};  // by MeasurementRejection
  std::uint64_t rejected_total() const noexcept;
  std::uint64_t rejected_count(MeasurementRejection r) const noexcept {
    return rejected[static_cast<std::size_t>(r)];
  }
  std::string last_rejection;      // what was wrong with the newest rejected sample ("" if none)
  std::uint64_t last_frame = 0;    // frame number of the newest accepted sample
  std::int64_t last_stamp_ns = 0;  // its capture stamp
  std::string error;               // a DDS failure on the receive thread ("" if none)
};

class DdsMeasurementInput;

/// The DDS measurement inputs of a run, for the bridge's diagnostics (BridgeSettings::
/// input_registry) where the bridge does not own them: `tasc run` makes its inputs through
/// measurement_input_factory() (run_inputs.hpp) and the hardware owns them. Non-owning: an input given a
/// registry (DdsMeasurementInput's constructor) joins it when it is constructed and leaves
/// it when it is destroyed, so a snapshot never sees one that is gone. Thread-safe; snapshot()
/// locks and calls each input's stats() (which locks too): never from the cycle thread.
class MeasurementInputRegistry {
 public:
  struct Entry {
    std::string sensor, topic;
    MeasurementInputStats stats;
  };
  /// Every input's sensor, topic and counters now, in the order they joined.
  std::vector<Entry> snapshot() const;
  std::size_t size() const;

 private:
  friend class DdsMeasurementInput;
  void join(const DdsMeasurementInput* in);
  void leave(const DdsMeasurementInput* in) noexcept;
  mutable std::mutex m_;
  std::vector<const DdsMeasurementInput*> inputs_;
};

class DdsMeasurementInput final : public hal::MeasurementSource {
 public:
  struct Settings {
    MeasurementStream stream;
    /// A stamp may be this much later than the receiver's CLOCK_MONOTONIC (clock sync error
    /// between hosts under PTP); later ones are rejected as stamp_future.
    std::int64_t max_future_ns = 1'000'000;
  };
  /// Checks the settings (std::invalid_argument naming the field); no DDS entity yet. With a
  /// `registry`, the input is in it from here to its destruction (its counters for the
  /// diagnostics of a bridge that does not own it).
  explicit DdsMeasurementInput(const Settings& s,
                               std::shared_ptr<MeasurementInputRegistry> registry = nullptr);
  ~DdsMeasurementInput() override;
  DdsMeasurementInput(const DdsMeasurementInput&) = delete;
  DdsMeasurementInput& operator=(const DdsMeasurementInput&) = delete;

  std::string_view name() const override;
  int value_count() const override;
  std::string_view value_name(int k) const override;
  /// Creates the participant and the reader (not real-time). False with `error` if DDS fails.
  bool start(std::string& error) override;
  /// Deletes the reader and the participant; the last accepted sample stays readable.
  void stop() override;
  /// Real-time: the newest accepted sample's values, each with its capture stamp and validity
  /// (a configured value the sample did not carry is invalid; before the first sample: all
  /// invalid, stamp 0). Wait-free, no allocation, no lock, no syscall. One cycle thread.
  void sample(std::int64_t now_ns, std::span<hal::MeasurementReading> out) override;

  /// Counters and the last rejection (any thread, not real-time: it locks and copies a string).
  MeasurementInputStats stats() const;
  /// The DDS topic it reads.
  const std::string& topic() const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// One thread at a time publishes (it reuses its sample's storage).
class DdsMeasurementPublisher {
 public:
  /// Creates the participant and the writer (discovery starts at once). Throws
  /// std::invalid_argument for a bad stream, DdsError when DDS fails.
  explicit DdsMeasurementPublisher(const MeasurementStream& s);
  ~DdsMeasurementPublisher();
  DdsMeasurementPublisher(const DdsMeasurementPublisher&) = delete;
  DdsMeasurementPublisher& operator=(const DdsMeasurementPublisher&) = delete;

  /// Publishes one frame captured at `stamp_ns` (CLOCK_MONOTONIC of this host): values in the
  /// order of the stream's names, `valid` per value (empty: all valid). Returns its frame
  /// number (1, 2, ...). Throws std::invalid_argument for a wrong count, a stamp <= 0 or a valid
  /// value that is not finite (an invalid value is sent as 0). Not real-time (dds_write).
  std::uint64_t publish(std::int64_t stamp_ns, std::span<const double> values,
                        std::span<const bool> valid = {});
  /// Readers currently matched.
  int matched() const;
  const std::string& topic() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tasc::dds
