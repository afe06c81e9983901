// Commands from outside, checked before they reach the loop: known names, finite values,
// configured limits, a well-formed whole. A rejected command changes nothing; an accepted
// one becomes a fixed-size loop::LoopCommand applied at one cycle boundary.
#pragma once

#include <tasc/loop/telemetry.hpp>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace tasc::dds {

using NamedValues = std::vector<std::pair<std::string, double>>;

/// A command as sent (rt/tasc/command, or `tasc set`).
struct CommandRequest {
  std::uint8_t mode = 0;        // 0: unchanged, else loop::LoopMode
  NamedValues references;       // output -> y_d target
  NamedValues reference_rates;  // output -> max |ydot_d| (> 0; +inf: step)
  NamedValues gains;            // output -> K_p
  NamedValues weights;          // output -> W_y (0: the constraint off)
  NamedValues parameters;       // tunable parameter -> value
};

/// The configured limits (tasc run --dds-... options, docs/dds.md).
struct CommandLimits {
  /// A reference stays within the output's start target +- span x its tolerance.
  double reference_span = 100;
  double gain_max = 50;     // 1/s, K_p in [0, gain_max]
  double weight_max = 1e3;  // W_y in [0, weight_max]
};

/// The reason classes, the first word(s) of a rejection reason.
inline constexpr const char* kMalformed = "malformed";
inline constexpr const char* kNonFinite = "non-finite";
inline constexpr const char* kOutOfLimits = "out of limits";
inline constexpr const char* kUnknownName = "unknown name";
inline constexpr const char* kWouldFault = "would fault";
inline constexpr const char* kQueueFull = "queue full";

/// A bound of the task file at or beyond this magnitude means "none" (the compiler's +-1e300).
inline constexpr double kUnboundedParameter = 1e299;
/// Where the task file gives a tunable parameter no finite bound, commands keep it within
/// its default -/+ this many times |default| (+-this much when the default is 0).
inline constexpr double kParameterFallbackSpan = 10;

struct ParameterRange {
  double min = 0, max = 0;
  bool min_from_task = false, max_from_task = false;  // else the fallback around the default
};
/// The finite range a commanded value of a tunable parameter must lie in: the task file's
/// `min`..`max` where finite, else the fallback span around its default (see above).
ParameterRange parameter_range(double task_min, double task_max, double default_value);

struct Validation {
  bool accepted = false;
  std::string reason;  // "<class>: <what>" when rejected
  loop::LoopCommand command;
};

Validation validate(const CommandRequest& c, const loop::LoopLayout& layout, const CommandLimits& limits);

/// The model check of a validated command that changes tunable parameters
/// (layout.model_check; nothing to check otherwise): `values` are the tunable parameters as the
/// loop will have them just before `c` (in layout.parameters order), `latest` the newest state.
/// "" if the next cycle would run, else the reason ("would fault: parameter 'x' = v: ...").
std::string check_model(const loop::LoopCommand& c, const loop::LoopLayout& layout,
                        std::vector<double> values, const loop::LoopState* latest);

/// `values` (layout.parameters order) with the parameter changes of `c` applied.
void apply_parameters(const loop::LoopCommand& c, const loop::LoopLayout& layout,
                      std::vector<double>& values);

}  // namespace tasc::dds
