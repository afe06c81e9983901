// Commands from outside, checked before they reach the loop: known names, finite values,
// configured limits, a well-formed whole. A rejected command changes nothing; an accepted
// one becomes a fixed-size runtime::LoopCommand applied at one cycle boundary.
#pragma once

#include <tasc/runtime/telemetry.hpp>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace tasc::dds {

using NamedValues = std::vector<std::pair<std::string, double>>;

/// A command as sent (rt/tasc/command, or `tasc set`).
struct CommandRequest {
  std::uint8_t mode = 0;        // 0: unchanged, else runtime::LoopMode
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

struct Validation {
  bool accepted = false;
  std::string reason;  // "<class>: <what>" when rejected
  runtime::LoopCommand command;
};

Validation validate(const CommandRequest& c, const runtime::LoopLayout& layout, const CommandLimits& limits);

}  // namespace tasc::dds
