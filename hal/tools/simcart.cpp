// tasc-simcart: the simulated cart's CiA 402 drives (joints and wheels, from the hardware
// configuration) on a CAN interface, with fault injection from the command line
// (--inject "COMMAND@SECONDS") or the control socket (--control PATH).
#include "control_socket.hpp"

#include <tasc/hal/canopen/simulated_drive.hpp>
#include <tasc/hal/canopen_backend.hpp>
#include <tasc/hal/socketcan_bus.hpp>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>

namespace {
volatile std::sig_atomic_t stop_requested = 0;
void on_signal(int) {
  stop_requested = 1;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace tasc::hal;
  CLI::App app{"tasc-simcart: simulated CiA 402 drives on a CAN interface"};
  std::string config_path, interface, control = "/tmp/tasc-simcart.sock";
  std::vector<std::string> injections;
  double duration = 0;
  app.add_option("--config", config_path, "hardware configuration (YAML)")->required();
  app.add_option("--interface", interface, "CAN interface (default: canopen.interface of the configuration)");
  bool no_control = false;
  app.add_option("--control", control, "fault-injection control socket (unix datagram)");
  app.add_flag("--no-control", no_control, "no control socket");
  app.add_option(
      "--inject", injections,
      "COMMAND@SECONDS after start, e.g. 'heartbeat-stop 3@5' "
      "(heartbeat-stop N, fault N CODE, tpdo-drop N [COUNT], tpdo-delay N MS, bus-off, clear [N])");
  app.add_option("--duration", duration, "exit after this many seconds (0 = until SIGINT/SIGTERM)");
  CLI11_PARSE(app, argc, argv);
  if (no_control) control.clear();

  try {
    const HalConfig config = load_hal_config(config_path);
    if (interface.empty()) interface = config.canopen.interface;
    SocketCanBus bus(interface);
    canopen::SimulatedDriveSet drives(config, bus);
    struct Pending {
      std::string command;
      std::int64_t at_ns;
    };
    std::vector<Pending> pending;
    for (const auto& s : injections) {
      const auto at = s.rfind('@');
      if (at == std::string::npos)
        throw std::invalid_argument("--inject '" + s + "': expected COMMAND@SECONDS");
      pending.push_back({s.substr(0, at), static_cast<std::int64_t>(std::stod(s.substr(at + 1)) * 1e9)});
    }
    const int control_fd = control.empty() ? -1 : tools::bind_datagram_socket(control);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    MonotonicClock clock;
    const std::int64_t t0 = clock.now_ns();
    drives.power_on(t0);
    std::cout << "tasc-simcart: " << drives.size() << " drives (nodes";
    for (int i = 0; i < drives.size(); ++i) std::cout << ' ' << drives.drive(i).node();
    std::cout << ") on " << interface << (control_fd >= 0 ? ", control socket " + control : std::string())
              << std::endl;
    while (!stop_requested) {
      const std::int64_t now = clock.now_ns();
      if (duration > 0 && now - t0 > static_cast<std::int64_t>(duration * 1e9)) break;
      pollfd p[2] = {{bus.fd(), POLLIN, 0}, {control_fd, POLLIN, 0}};
      ::poll(p, control_fd >= 0 ? 2 : 1, 1);
      drives.process(clock.now_ns());
      for (auto it = pending.begin(); it != pending.end();)
        if (clock.now_ns() - t0 >= it->at_ns) {
          const std::string err = drives.command(it->command, clock.now_ns());
          std::cout << "tasc-simcart: inject '" << it->command << "': " << (err.empty() ? "ok" : err)
                    << std::endl;
          it = pending.erase(it);
        } else {
          ++it;
        }
      if (control_fd >= 0 && (p[1].revents & POLLIN)) {
        char buf[512];
        sockaddr_un from{};
        socklen_t len = sizeof from;
        const ssize_t n =
            ::recvfrom(control_fd, buf, sizeof buf - 1, 0, reinterpret_cast<sockaddr*>(&from), &len);
        if (n > 0) {
          buf[n] = 0;
          const std::string err = drives.command(buf, clock.now_ns());
          std::cout << "tasc-simcart: control '" << buf << "': " << (err.empty() ? "ok" : err) << std::endl;
          const std::string answer = err.empty() ? "ok" : "error: " + err;
          if (len > sizeof(sa_family_t))
            ::sendto(control_fd, answer.data(), answer.size(), 0, reinterpret_cast<sockaddr*>(&from), len);
        }
      }
    }
    if (control_fd >= 0) {
      ::close(control_fd);
      ::unlink(control.c_str());
    }
    // What the drives did, for a HIL check that positions crossed the bus.
    for (int i = 0; i < drives.size(); ++i) {
      char line[160];
      std::snprintf(line, sizeof line, "tasc-simcart: final node %d position %.9f rad (%.6f counts/rad)",
                    drives.drive(i).node(), drives.drive(i).position_rad(),
                    config.drives[static_cast<std::size_t>(i)].counts_per_rad());
      std::cout << line << '\n';
    }
    std::cout << "tasc-simcart: stopped" << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "tasc-simcart: " << e.what() << std::endl;
    return 2;
  }
}
