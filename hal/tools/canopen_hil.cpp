// tasc-canopen-hil: the master-side hardware-in-the-loop client. Brings up every drive of
// the configuration over a CAN interface (or, with --in-memory, over an in-process bus to
// simulated drives), runs cyclic SYNC and velocity commands, checks the recorded frames
// and the fault reactions, prints PASS/FAIL per check and exits non-zero on any failure.
#include "control_socket.hpp"
#include "hil_runner.hpp"

#include <tasc/hal/canopen/simulated_drive.hpp>
#include <tasc/hal/socketcan_bus.hpp>

#include <sched.h>
#include <sys/mman.h>
#include <CLI/CLI.hpp>

#include <iostream>

namespace {

using namespace tasc::hal;

// Simulated time: the in-process drives run in 100 us slices while the master sleeps.
using SimulatedClock = canopen::DriveSetClock;

class InProcessInjector : public hil::Injector {
 public:
  explicit InProcessInjector(canopen::SimulatedDriveSet& d) : drives_(d) {}
  std::string inject(const std::string& c, std::int64_t now_ns) override {
    return drives_.command(c, now_ns);
  }

 private:
  canopen::SimulatedDriveSet& drives_;
};

class SocketInjector : public hil::Injector {
 public:
  explicit SocketInjector(std::string path) : path_(std::move(path)) {}
  std::string inject(const std::string& c, std::int64_t) override {
    return tools::send_command(path_, c, 200);
  }

 private:
  std::string path_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tasc-canopen-hil: CANopen master hardware-in-the-loop checks against tasc-simcart"};
  std::string config_path, interface, control = "/tmp/tasc-simcart.sock";
  hil::HilOptions o;
  bool in_memory = false, no_faults = false, realtime = false;
  app.add_option("--config", config_path, "hardware configuration (YAML)")->required();
  app.add_option("--interface", interface, "CAN interface (default: canopen.interface of the configuration)");
  app.add_option("--control", control, "tasc-simcart's control socket");
  app.add_option("--seconds", o.seconds, "cyclic motion before the fault scenarios")
      ->check(CLI::PositiveNumber);
  app.add_option("--sync-tolerance", o.sync_tolerance,
                 "allowed SYNC interval deviation, fraction of the period");
  app.add_option("--sync-outliers", o.sync_outliers,
                 "fraction of SYNC intervals allowed outside the tolerance");
  app.add_option("--slack-ms", o.slack_ms, "added to every fault-reaction deadline");
  app.add_flag("--in-memory", in_memory, "simulated drives in-process, simulated time (no CAN needed)");
  app.add_flag("--no-faults", no_faults, "skip the fault-injection scenarios");
  app.add_flag("--realtime", realtime, "SCHED_FIFO 80 and mlockall (best effort)");
  CLI11_PARSE(app, argc, argv);
  o.faults = !no_faults;
  try {
    const HalConfig config = load_hal_config(config_path);
    int failures = 0;
    if (in_memory) {
      canopen::InMemoryCanNetwork net(2);
      canopen::SimulatedDriveSet drives(config, net.endpoint(1));
      SimulatedClock clock(drives);
      drives.power_on(clock.now_ns());
      InProcessInjector inj(drives);
      failures = hil::run_hil(config, net.endpoint(0), clock, inj, o, std::cout);
    } else {
      if (realtime) {
        sched_param p{};
        p.sched_priority = 80;
        if (sched_setscheduler(0, SCHED_FIFO, &p) != 0)
          std::cout << "note: SCHED_FIFO not available" << std::endl;
        if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) std::cout << "note: mlockall failed" << std::endl;
      }
      SocketCanBus bus(interface.empty() ? config.canopen.interface : interface);
      MonotonicClock clock;
      SocketInjector inj(control);
      failures = hil::run_hil(config, bus, clock, inj, o, std::cout);
    }
    std::cout << (failures == 0 ? "PASS" : "FAIL") << " tasc-canopen-hil: " << failures << " failed check(s)"
              << std::endl;
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cout << "FAIL tasc-canopen-hil: " << e.what() << std::endl;
    return 2;
  }
}
