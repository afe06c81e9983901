// The settings of the simulated world (world.hpp): what is true in the cell and how its
// sensors read. A light header: the loop's RunSettings embed these without the task math.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace tasc::sim {

/// Sensors that cannot see for a while.
struct Blackout {
  std::vector<std::string> measurements;  // names, or a prefix such as "b" for b.u and b.v
  double from = 0, to = 0;                // seconds of world time
};

/// A sensor that delivers at a frame rate, each frame `latency` after its capture.
struct SensorTiming {
  std::vector<std::string> measurements;  // names or prefixes, as Blackout
  double rate = 30;                       // Hz, frames at k / rate (> 0)
  double latency = 0;                     // s, >= 0
};

struct WorldSettings {
  double disturbance = 0.005;                 // true chi_u = nominal + U(-d, d) per coordinate (m, rad)
  std::map<std::string, double> uncertainty;  // true chi_u offsets by name, replacing the random ones
  std::uint64_t seed = 1;                     // the disturbance draw; the noise uses seed + 1
  double noise = 0;                           // std, in units of each measurement's tolerance
  std::map<std::string, double> teach;        // the first loop's features taught (default its .z = -0.005)
  /// Added to the taught chi_q (nq values). Empty: the default offset, 0.06, -0.08, 0.1, 0.05,
  /// -0.08, 0.1 (repeating) on the arm coordinates and 0.15 m, 0.1 m, 0.1 rad on the cart's.
  std::vector<double> start_offset;
  std::vector<Blackout> blackouts;
  std::vector<SensorTiming> timing;
  /// How the world's errors begin ("run: ...", "cell: ...").
  std::string context = "world";
};

}  // namespace tasc::sim
