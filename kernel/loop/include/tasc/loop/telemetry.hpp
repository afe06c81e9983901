// The loop's face to the outside while it runs (DDS, see bindings/dds): a task-independent,
// fixed-size picture of every cycle going out, and validated commands coming in.
//
//   out  The logging thread (non-real-time) hands every record it drains from the runner's
//        ring to LoopTelemetry::state() as a LoopState. state() must return quickly: the
//        DDS bridge copies it into its own ring and publishes from its own thread.
//   in   The real-time cycle pops LoopCommands from LoopTelemetry::commands() at the cycle
//        boundary (before compute), applies each whole and pushes {token, cycle} to
//        applied(). Both are lock-free SPSC rings; a command is validated before it is
//        pushed (a rejected one never reaches the loop).
#pragma once

#include <tasc/realtime/periodic_runner.hpp>
#include <tasc/realtime/spsc_ring.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tasc::loop {

/// Every vector of a published state fits in this many entries (rosta: 24 features).
inline constexpr int kMaxTelemetrySize = 64;
/// Changes in one command at most.
inline constexpr int kMaxCommandChanges = 64;

enum class LoopMode : std::uint8_t { run = 1, hold = 2, stop = 3 };

inline const char* to_string(LoopMode m) {
  switch (m) {
    case LoopMode::run: return "run";
    case LoopMode::hold: return "hold";
    case LoopMode::stop: return "stop";
  }
  return "unknown";
}

struct LoopState;

/// The task's model, asked before a command that changes tunable parameters goes to the loop
/// (the telemetry's own thread, never the real-time one; one caller at a time): could the next
/// cycle run with these values? The loop provides it (ClosedLoop's ParameterCheck, over the
/// compiled task), so the telemetry stays task-independent.
class CommandModelCheck {
 public:
  virtual ~CommandModelCheck() = default;
  /// `values`: every tunable parameter, in LoopLayout::parameters order, as they would be.
  /// `latest`: the newest published state (nullptr: none yet; the state at the start is used).
  /// "" if the next cycle would run, else why not (e.g. "the loops no longer resolve ...").
  virtual std::string check(const std::vector<double>& values, const LoopState* latest) = 0;
};

/// Names and sizes of the loop, and the settings it starts with (set-up, not real-time).
struct LoopLayout {
  std::string task;
  double rate = 0;  // Hz
  std::vector<std::string> outputs, units, robot, features, estimated, actuators;
  std::vector<double> tolerances;
  // the settings at the start (what commands change)
  std::vector<double> targets, target_rates, gains, weights;
  std::vector<std::string> parameters;                                 // tunable ones
  std::vector<int> parameter_index;                                    // into the kernel's P
  std::vector<double> parameter_values, parameter_min, parameter_max;  // min/max: the task file's
  std::vector<double> parameter_default;           // the task file's value (the fallback range is around it)
  std::shared_ptr<CommandModelCheck> model_check;  // nullptr: no model check
  /// The task's measurements (LoopState::z ...) and what each is bound to ("ft.fz", "chi_q").
  std::vector<std::string> measurements, measurement_sources;
};

/// One cycle as seen from outside.
struct LoopState {
  realtime::CycleTiming timing;
  double t = 0;  // simulated time, s (the CSV's t)
  LoopMode mode = LoopMode::run;
  std::uint32_t kernel_faults = 0;  // raised in this cycle
  int nq = 0, na = 0, ny = 0, nf = 0, ne = 0, nz = 0;
  std::array<double, kMaxTelemetrySize> q{}, command{}, y{}, y_d{}, f_hat{}, u_hat{};
  std::array<bool, kMaxTelemetrySize> valid{};  // per output
  /// Per measurement (LoopLayout::measurements): the value the kernel got (0 when invalid),
  /// whether it was valid (the source's verdict within the binding's max age), its age in s.
  std::array<double, kMaxTelemetrySize> z{}, z_age{};
  std::array<bool, kMaxTelemetrySize> z_valid{};
  int stale = 0;  // valid measurements the kernel did not use in this cycle (too old)
  std::uint64_t overruns = 0, missed_periods = 0, ring_dropped = 0;  // of the run so far
};

struct LoopChange {
  enum Kind : std::uint8_t { reference, reference_rate, gain, weight, parameter };
  Kind kind = reference;
  int index = 0;  // output, or tunable parameter index into P
  double value = 0;
};

struct LoopCommand {
  std::uint64_t token = 0;
  std::uint8_t mode = 0;  // 0: unchanged, else LoopMode
  int count = 0;
  std::array<LoopChange, kMaxCommandChanges> changes{};
};

struct LoopCommandApplied {
  std::uint64_t token = 0;
  std::uint64_t cycle = 0;  // the cycle whose compute used it first
};

class LoopTelemetry {
 public:
  virtual ~LoopTelemetry() = default;
  /// Before the first cycle.
  virtual void begin(const LoopLayout& layout) = 0;
  /// The logging thread, every record of the ring; must not block.
  virtual void state(const LoopState& s) = 0;
  /// After the last cycle (the logging thread has finished).
  virtual void end(const realtime::RunnerReport& report) = 0;
  /// Commands for the cycle (nullptr: commands are off) and their acknowledgement.
  virtual realtime::SpscRing<LoopCommand>* commands() noexcept { return nullptr; }
  virtual realtime::SpscRing<LoopCommandApplied>* applied() noexcept { return nullptr; }
};

}  // namespace tasc::loop
