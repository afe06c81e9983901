// The hardware-in-the-loop run of tasc-canopen-hil: bring-up, cyclic motion, the frame
// checks and the fault-injection scenarios, against any bus and clock. Over vcan0 it
// talks to tasc-simcart; with --in-memory (and in CTest) to simulated drives in-process.
#pragma once

#include <tasc/hal/canopen/can_bus.hpp>
#include <tasc/hal/canopen_backend.hpp>
#include <tasc/hal/hal_config.hpp>

#include <ostream>
#include <string>

namespace tasc::hal::hil {

/// Sends a fault-injection command to the drives ("" = done, otherwise an error).
class Injector {
 public:
  virtual ~Injector() = default;
  virtual std::string inject(const std::string& command, std::int64_t now_ns) = 0;
};

struct HilOptions {
  double seconds = 2.0;         // cyclic motion before the scenarios
  double sync_tolerance = 0.5;  // of the period
  double sync_outliers = 0.01;  // fraction of intervals allowed outside the tolerance
  double slack_ms = 0.0;        // added to every reaction deadline (scheduling in a VM)
  bool faults = true;           // run the fault-injection scenarios
};

/// Runs everything, prints one "PASS name: detail" / "FAIL name: detail" line per check
/// and returns the number of failed checks.
int run_hil(const HalConfig& config, canopen::CanBus& bus, Clock& clock, Injector& injector,
            const HilOptions& options, std::ostream& out);

}  // namespace tasc::hal::hil
