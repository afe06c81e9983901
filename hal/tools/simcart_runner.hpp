// The simulated cart on a CAN interface (tasc-simcart, `tasc simcart`): the CiA 402 drives and
// the CANopen sensor nodes of a hardware configuration, fault injection from the command line
// (--inject "COMMAND@SECONDS", "COMMAND@move+SECONDS", "COMMAND@loop+SECONDS") or the control
// socket (--control PATH), and with --record the checks of what the master did (its heartbeat
// period, the largest SYNC gap, after each injected fault and each `mark NAME` (a reference
// time, e.g. a signal to the master) the stop sequence, with --stop-ramp-ms the ramp to zero).
//
// The sensor nodes' values come from a SimcartWorld if one is given: `tasc simcart` computes
// them from the drives' positions and the true world (kernel/sim), and adds the DDS sensors
// (a vision process). tasc-simcart has none: its nodes send what the `value` command sets (0).
#pragma once

#include <tasc/hal/canopen/simulated_drive.hpp>
#include <tasc/hal/hal_config.hpp>

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace tasc::hal::tools {

struct SimcartOptions {
  std::string config_path, interface, control = "/tmp/tasc-simcart.sock";
  bool no_control = false;
  std::vector<std::string> injections;
  double duration = 0;  // s, 0: until SIGINT / SIGTERM
  bool record = false;
  double heartbeat_tolerance = 0.03, max_sync_gap_ms = 0, stop_deadline_ms = -1, stop_ramp_ms = 0;
};

/// --config --interface --control --no-control --inject --duration --record and the checks'
/// options, on `app`. `extra_commands`: the world's commands for the --inject help.
void add_simcart_options(CLI::App& app, SimcartOptions& o, const std::string& extra_commands = "");

/// What a simulation adds to the drives and the sensor nodes.
class SimcartWorld {
 public:
  virtual ~SimcartWorld() = default;
  /// Once, before the drives power on (not real-time): set the sensor nodes' providers, start
  /// other sensors. t0_ns: CLOCK_MONOTONIC now.
  virtual void attach(canopen::SimulatedDriveSet& drives, std::int64_t t0_ns) = 0;
  /// After every pass over the bus (about every millisecond).
  virtual void tick(std::int64_t now_ns) = 0;
  /// A fault-injection command of the world's own (e.g. for a DDS sensor); nullopt: not one
  /// of its commands (the drive set's then), "" done, otherwise the error.
  virtual std::optional<std::string> command(const std::string& /*line*/, std::int64_t /*now_ns*/) {
    return std::nullopt;
  }
  /// One line: what it simulates.
  virtual std::string describe() const = 0;
  /// At the end: what it did (frames published, ...).
  virtual void report(std::ostream& /*out*/) {}
};

/// Runs until --duration or SIGINT / SIGTERM. Returns the exit status: 0, 2 on an error
/// (printed on stderr), 3 when a --record check failed.
int run_simcart(const SimcartOptions& o, SimcartWorld* world = nullptr);

}  // namespace tasc::hal::tools
