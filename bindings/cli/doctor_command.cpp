// `tasc doctor`: is this PC ready to run the loop? One row per check (kernel, limits,
// capabilities, CPUs, the configuration's CAN interfaces, the DDS interface, a measured
// wake-up latency at the configured period), each pass / warn / fail with the fix. The
// exit status is the worst verdict: 0 pass, 1 warn, 2 fail. The checks live in
// kernel/realtime (readiness.hpp) and hal (can_interface_status.hpp); this is their face.
#include "doctor_command.hpp"

#include "options.hpp"

#include <tasc/hal/can_interface_status.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/realtime/readiness.hpp>

#include <tasc/json.hpp>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

namespace tasc::cli {
namespace {

using realtime::Check;
using realtime::Verdict;

struct DoctorOptions {
  std::string hal;
  std::vector<std::string> can;
  std::string dds_interface;
  double rate = 1000;
  int priority = 80;
  int cpu = -1;
  double latency_seconds = 2;
  bool json = false;
};

Check can_check(const std::string& name) {
  const hal::CanInterfaceStatus s = hal::query_can_interface(name);
  const std::string id = "can." + name;
  const auto row = [&](Verdict v, std::string summary, std::string fix = "") {
    return Check{id, v, std::move(summary), v == Verdict::pass ? "" : std::move(fix)};
  };
  if (!s.kernel_can)
    return row(Verdict::fail, "the kernel has no CAN support (socket(AF_CAN): " + s.kernel_error + ")",
               "a kernel with CAN, CAN_RAW and the controller's driver (Debian's linux-image-amd64 has them: "
               "modprobe can-raw)");
  if (!s.exists)
    return row(Verdict::fail, "no interface '" + name + "'",
               "ip link set " + name + " type can bitrate 1000000 restart-ms 100 && ip link set " + name +
                   " up (or for a virtual bus: ip link add dev " + name + " type vcan)");
  if (!s.error.empty())
    return row(Verdict::warn, "'" + name + "': " + s.error, "ip -details link show " + name);
  if (!s.up) return row(Verdict::fail, "'" + name + "' is down", "ip link set " + name + " up");
  if (s.kind == "vcan" || s.kind == "vxcan")
    return row(Verdict::pass,
               "'" + name + "' is up, virtual CAN (" + s.kind + ": no bit timing, no bus errors)");
  std::string found = "'" + name + "' " + (s.kind.empty() ? "" : "(" + s.kind + ") ") + "up";
  if (s.has_can_info) {
    found += ", " + (s.bitrate ? std::to_string(s.bitrate) + " bit/s" : std::string("no bitrate")) +
             ", state " + (s.state.empty() ? "unknown" : s.state) + ", restart-ms " +
             std::to_string(s.restart_ms) + ", errors tx " + std::to_string(s.tx_errors) + " rx " +
             std::to_string(s.rx_errors);
  }
  found += ", txqueuelen " + std::to_string(s.txqueuelen);
  if (s.has_can_info && s.bitrate == 0)
    return row(Verdict::fail, found,
               "ip link set " + name + " down; ip link set " + name +
                   " type can bitrate 1000000 restart-ms 100; ip link set " + name + " up");
  if (s.state == "bus-off" || s.state == "stopped" || !s.running)
    return row(Verdict::fail, found + (s.running ? "" : ", not running"),
               "check the wiring and termination (120 ohm at both ends), then ip link set " + name +
                   " type can restart");
  if (s.state == "error-passive" || s.state == "error-warning" || s.tx_errors || s.rx_errors)
    return row(Verdict::warn, found + ": the bus has errors",
               "check the wiring, termination and bit rate of every node");
  if (s.has_can_info && s.restart_ms == 0)
    return row(Verdict::warn, found + ": a bus-off needs a manual restart",
               "ip link set " + name + " type can restart-ms 100");
  if (s.txqueuelen < 64)
    return row(Verdict::warn,
               found + ": a cycle's burst (SYNC, heartbeat, one RPDO per drive) can fill the queue",
               "ip link set " + name + " txqueuelen 1000");
  return row(Verdict::pass, found);
}

int doctor(const DoctorOptions& o) {
  std::vector<Check> checks;
  std::vector<std::string> can = o.can;
  if (!o.hal.empty()) {
    try {
      const hal::HalConfig c = hal::load_hal_config(o.hal);
      if (c.backend == hal::BackendKind::socketcan) can.push_back(c.canopen.interface);
      checks.push_back(
          Check{"config", Verdict::pass, o.hal + ": " + std::to_string(c.drives.size()) + " drives", ""});
    } catch (const hal::ConfigError& e) {
      checks.push_back(Check{"config", Verdict::fail, e.what(), "fix the file (tasc config check)"});
    }
  }
  realtime::ReadinessTarget t;
  t.priority = o.priority;
  t.cpu = o.cpu;
  checks.push_back(realtime::check_preempt_rt());
  checks.push_back(realtime::check_rtprio(t));
  checks.push_back(realtime::check_memlock(t));
  checks.push_back(realtime::check_cap_sys_nice());
  checks.push_back(realtime::check_isolated_cpus(t));
  checks.push_back(realtime::check_governor(t));
  checks.push_back(realtime::check_smt(t));
  for (const auto& c : can) checks.push_back(can_check(c));
  if (!o.dds_interface.empty())
    checks.push_back(realtime::check_network_interface(o.dds_interface, "dds.interface"));
  const auto period = static_cast<std::int64_t>(std::llround(1e9 / o.rate));
  checks.push_back(realtime::judge_latency(realtime::measure_wakeup_latency(period, o.latency_seconds, t)));

  const Verdict w = realtime::worst(checks);
  if (o.json) {
    json::Json j;
    j["verdict"] = realtime::to_string(w);
    j["checks"] = json::Json::array();
    for (const auto& c : checks)
      j["checks"].push_back({{"id", c.id},
                             {"verdict", realtime::to_string(c.verdict)},
                             {"summary", c.summary},
                             {"fix", c.fix}});
    std::cout << json::line(j) << "\n";
  } else {
    std::size_t width = 0;
    for (const auto& c : checks) width = std::max(width, c.id.size());
    for (const auto& c : checks) {
      std::cout << realtime::to_string(c.verdict) << "  " << c.id << std::string(width - c.id.size() + 2, ' ')
                << c.summary << "\n";
      if (!c.fix.empty()) std::cout << "      " << std::string(width + 2, ' ') << "fix: " << c.fix << "\n";
    }
    std::cout << "doctor: " << realtime::to_string(w) << "\n";
  }
  return static_cast<int>(w);
}

}  // namespace

void add_doctor_command(CLI::App& app) {
  auto o = std::make_shared<DoctorOptions>();
  CLI::App* c = app.add_subcommand(
      "doctor", "check this PC's real-time readiness (pass / warn / fail; exit status 0 / 1 / 2)");
  c->add_option("--hal", o->hal, "a hal configuration: its CAN interface is checked too")
      ->check(CLI::ExistingFile);
  c->add_option("--can", o->can, "a CAN interface to check (repeatable)");
  c->add_option("--dds-interface", o->dds_interface, "the network interface DDS will use");
  c->add_option("--rate", o->rate, "the control rate the latency is measured at")
      ->check(number(loop::limits::rate))
      ->capture_default_str();
  c->add_option("--priority", o->priority, "the SCHED_FIFO priority the loop will ask for (0: none)")
      ->check(integer(0, 99))
      ->capture_default_str();
  c->add_option("--cpu", o->cpu, "the control CPU (-1: the last online CPU)")
      ->check(integer(-1, 4095))
      ->capture_default_str();
  c->add_option("--latency-seconds", o->latency_seconds, "how long the wake-up latency is measured")
      ->check(number(loop::SettingRange{0, 600, true, "s"}))
      ->capture_default_str();
  c->add_flag("--json", o->json, "the checks as JSON on stdout");
  c->callback([o] {
    const int rc = doctor(*o);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace tasc::cli
