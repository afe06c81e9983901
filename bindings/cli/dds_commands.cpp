// `tasc run --dds`, `tasc monitor` and `tasc set` (docs/dds.md).
#include "dds_commands.hpp"

#include "options.hpp"

#include <tasc/dds/endpoint.hpp>
#include <tasc/dds/json.hpp>
#include <tasc/dds/measurement.hpp>
#include <tasc/realtime/rt_setup.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>
#include <vector>

#include "tasc_msgs.h"

namespace tasc::cli {

namespace {

// The ranges of the monitor's and set's options (the run's, also its DDS ones, are loop::limits).
constexpr loop::SettingRange kTimeout{0, 1e6, false, "s"};  // 0: never
constexpr loop::SettingRange kSetTimeout{0, 1e6, true, "s"};
constexpr loop::SettingRange kRefresh{0, 3600, false, "s"};
constexpr long long kMaxCount = 10'000'000;  // --latency keeps one time stamp per state

// ----- tasc monitor --------------------------------------------------------------------------------
struct MonitorOptions {
  dds::NetworkSettings net;
  long count = 0;  // states, 0: until interrupted
  bool json = false, diagnostics_only = false, latency = false;
  double timeout = 10, refresh = 0.2;
};

/// Copies of the strings the interactive display needs.
struct Names {
  std::string task;
  std::vector<std::string> outputs, units, measurements;
  std::vector<double> weights;
  bool known = false;
};

/// Publish -> take latency, taken in a data-available listener on Cyclone's receive thread
/// (no second wake-up of an application thread; ddsperf's default mode as well).
struct LatencyProbe {
  std::vector<std::int64_t> ns;
  std::atomic<std::size_t> count{0};
  std::atomic<int> error{0};
};

void on_state(dds_entity_t reader, void* arg) {
  auto& probe = *static_cast<LatencyProbe*>(arg);
  std::array<void*, 16> samples{};
  std::array<dds_sample_info_t, 16> infos{};
  const dds_return_t n = dds_take(reader, samples.data(), infos.data(), samples.size(), samples.size());
  const std::int64_t now = realtime::monotonic_ns();
  if (n < 0) {
    probe.error = n;
    return;
  }
  for (int i = 0; i < n; ++i) {
    const std::size_t k = probe.count.load(std::memory_order_relaxed);
    if (infos[static_cast<size_t>(i)].valid_data && k < probe.ns.size()) {
      probe.ns[k] =
          now - static_cast<const tasc_msgs_msg_dds__State_*>(samples[static_cast<size_t>(i)])->publish_ns;
      probe.count.store(k + 1, std::memory_order_release);
    }
  }
  if (n > 0 && dds_return_loan(reader, samples.data(), n) < 0) probe.error = -1;
}

int measure_latency(const MonitorOptions& o) {
  LatencyProbe probe;
  probe.ns.assign(static_cast<size_t>(o.count), 0);
  dds::Participant p(o.net);
  dds::Listener listener(&probe);
  dds_lset_data_available(listener.get(), on_state);
  dds::Reader<tasc_msgs_msg_dds__State_> state(p, tasc_msgs_msg_dds__State__desc,
                                               dds::topic_name(o.net, "state"), dds::TopicQos::state_all,
                                               &listener);
  std::size_t seen = 0;
  std::int64_t last_data = realtime::monotonic_ns();
  while (probe.count.load(std::memory_order_acquire) < probe.ns.size()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const std::int64_t now = realtime::monotonic_ns();
    if (const std::size_t c = probe.count.load(std::memory_order_acquire); c != seen)
      seen = c, last_data = now;
    if (probe.error) throw dds::DdsError("dds_take in the listener", probe.error);
    if (o.timeout > 0 && now - last_data > static_cast<std::int64_t>(o.timeout * 1e9)) {
      std::fprintf(stderr, "tasc monitor: %zu of %ld states within the timeout\n", seen, o.count);
      return 1;
    }
  }
  std::vector<std::int64_t> v = probe.ns;
  std::sort(v.begin(), v.end());
  const auto q = [&](double f) {
    return static_cast<double>(
        v[std::min(v.size() - 1, static_cast<size_t>(f * static_cast<double>(v.size())))]);
  };
  std::printf(
      "{\"samples\": %zu, \"min_ns\": %.0f, \"median_ns\": %.0f, \"p99_ns\": %.0f, \"max_ns\": %.0f}\n",
      v.size(), q(0), q(0.5), q(0.99), q(1.0));
  return 0;
}

int monitor(const MonitorOptions& o) {
  if (o.latency) return measure_latency(o);
  dds::Participant p(o.net);
  dds::Reader<tasc_msgs_msg_dds__Diagnostics_> diag(p, tasc_msgs_msg_dds__Diagnostics__desc,
                                                    dds::topic_name(o.net, "diagnostics"),
                                                    dds::TopicQos::diagnostics);
  std::unique_ptr<dds::Reader<tasc_msgs_msg_dds__State_>> state;
  if (!o.diagnostics_only)
    state = std::make_unique<dds::Reader<tasc_msgs_msg_dds__State_>>(
        p, tasc_msgs_msg_dds__State__desc, dds::topic_name(o.net, "state"), dds::TopicQos::state_all);
  const std::int64_t t0 = realtime::monotonic_ns();
  std::int64_t last_data = t0, last_draw = 0;
  long states = 0;
  Names names;
  std::string screen;
  const auto draw = [&](const tasc_msgs_msg_dds__State_& s) {
    std::ostringstream out;
    out << "\033[H\033[J"
        << "tasc monitor  " << dds::topic_name(o.net, "state") << "  domain " << o.net.domain_id << "\n";
    char line[256];
    std::snprintf(line, sizeof line, "task %s  cycle %llu  t %.3f s  mode %s  faults %u/%u\n",
                  names.task.c_str(), static_cast<unsigned long long>(s.cycle), s.t,
                  loop::to_string(static_cast<loop::LoopMode>(s.mode)), s.kernel_faults, s.runner_faults);
    out << line;
    std::snprintf(
        line, sizeof line, "latency %.1f us  compute %.1f us  overruns %llu  missed %llu  ring drops %llu\n",
        s.latency_ns / 1e3, s.compute_ns / 1e3, static_cast<unsigned long long>(s.overruns),
        static_cast<unsigned long long>(s.missed_periods), static_cast<unsigned long long>(s.ring_dropped));
    out << line;
    std::snprintf(line, sizeof line, "%-16s %14s %14s %14s %-6s %s\n", "output", "reference", "value",
                  "error", "unit", "");
    out << line;
    for (std::uint32_t i = 0; i < s.y._length; ++i) {
      const std::string name = i < names.outputs.size() ? names.outputs[i] : "y[" + std::to_string(i) + "]";
      const std::string unit = i < names.units.size() ? names.units[i] : "";
      const bool off = i < names.weights.size() && names.weights[i] == 0;
      const bool valid = i < s.valid._length && s.valid._buffer[i];
      std::snprintf(line, sizeof line, "%-16s %14.6g %14.6g %14.6g %-6s %s%s\n", name.c_str(),
                    s.y_d._buffer[i], s.y._buffer[i], s.y._buffer[i] - s.y_d._buffer[i], unit.c_str(),
                    valid ? "" : "not seen ", off ? "constraint off" : "");
      out << line;
    }
    std::snprintf(line, sizeof line, "%-16s %14s %10s  %u stale (valid, too old for the kernel)\n",
                  "measurement", "value", "age ms", s.stale);
    out << line;
    for (std::uint32_t i = 0; i < s.z._length; ++i) {
      const std::string name =
          i < names.measurements.size() ? names.measurements[i] : "z[" + std::to_string(i) + "]";
      const bool valid = i < s.z_valid._length && s.z_valid._buffer[i];
      char age[32] = "-";
      if (valid && i < s.z_age._length) std::snprintf(age, sizeof age, "%.1f", s.z_age._buffer[i] * 1e3);
      std::snprintf(line, sizeof line, "%-16s %14.6g %10s  %s\n", name.c_str(), s.z._buffer[i], age,
                    valid ? "" : "not valid");
      out << line;
    }
    std::fputs(out.str().c_str(), stdout);
    std::fflush(stdout);
  };
  for (;;) {
    bool got = false;
    diag.take([&](const tasc_msgs_msg_dds__Diagnostics_& d) {
      got = true;
      names.known = true;
      names.task = d.task ? d.task : "";
      names.outputs.clear();
      names.units.clear();
      for (std::uint32_t i = 0; i < d.outputs._length; ++i) names.outputs.emplace_back(d.outputs._buffer[i]);
      for (std::uint32_t i = 0; i < d.units._length; ++i) names.units.emplace_back(d.units._buffer[i]);
      names.measurements.clear();
      for (std::uint32_t i = 0; i < d.measurements._length; ++i)
        names.measurements.emplace_back(d.measurements._buffer[i]);
      names.weights.assign(d.weights._buffer, d.weights._buffer + d.weights._length);
      if (o.json || o.diagnostics_only)
        std::printf(
            "%s\n",
            dds::diagnostics_json(d, static_cast<double>(realtime::monotonic_ns() - t0) * 1e-9).c_str());
    });
    if (o.diagnostics_only && got) return 0;
    if (state)
      state->take([&](const tasc_msgs_msg_dds__State_& s) {
        const std::int64_t take = realtime::monotonic_ns();
        got = true;
        if (o.count > 0 && states >= o.count) return;
        ++states;
        if (o.json)
          std::printf("%s\n", dds::state_json(s, take).c_str());
        else if (take - last_draw >= static_cast<std::int64_t>(o.refresh * 1e9)) {
          draw(s);
          last_draw = take;
        }
      });
    const std::int64_t now = realtime::monotonic_ns();
    if (got) {
      last_data = now;
      if (o.json) std::fflush(stdout);
    }
    if (o.count > 0 && states >= o.count) break;
    if (o.timeout > 0 && now - last_data > static_cast<std::int64_t>(o.timeout * 1e9)) {
      std::fprintf(stderr, "tasc monitor: nothing on %s for %.1f s (domain %d)%s\n",
                   dds::topic_name(o.net, o.diagnostics_only ? "diagnostics" : "state").c_str(), o.timeout,
                   o.net.domain_id,
                   states ? "" : ": is `tasc run --dds` running with the same --domain/--namespace?");
      return 1;
    }
    if (state)
      state->wait(DDS_MSECS(20));
    else
      diag.wait(DDS_MSECS(20));
  }
  return 0;
}

// ----- tasc set --------------------------------------------------------------------------------------
struct SetOptions {
  dds::NetworkSettings net;
  std::vector<std::string> references, rates, gains, weights, parameters;
  std::string mode;
  int raw_mode = -1;
  double timeout = 10;
  bool json = false;
};

// The texts passed named_any_number(); the run checks the values and replies.
dds::NamedValues parse(const std::vector<std::string>& items) {
  dds::NamedValues v;
  for (const auto& s : items) v.push_back(split_named(s));
  return v;
}

int set(const SetOptions& o) {
  dds::CommandRequest req;
  req.references = parse(o.references);
  req.reference_rates = parse(o.rates);
  req.gains = parse(o.gains);
  req.weights = parse(o.weights);
  req.parameters = parse(o.parameters);
  if (!o.mode.empty()) req.mode = static_cast<std::uint8_t>(o.mode == "run" ? 1 : o.mode == "hold" ? 2 : 3);
  if (o.raw_mode >= 0) req.mode = static_cast<std::uint8_t>(o.raw_mode);

  dds::Participant p(o.net);
  dds::Reader<tasc_msgs_msg_dds__CommandReply_> replies(p, tasc_msgs_msg_dds__CommandReply__desc,
                                                        dds::topic_name(o.net, "command_reply"),
                                                        dds::TopicQos::command);
  dds::Writer<tasc_msgs_msg_dds__Command_> commands(
      p, tasc_msgs_msg_dds__Command__desc, dds::topic_name(o.net, "command"), dds::TopicQos::command);
  const std::int64_t deadline = realtime::monotonic_ns() + static_cast<std::int64_t>(o.timeout * 1e9);
  while (commands.matched() < 1 || replies.matched() < 1) {
    if (realtime::monotonic_ns() > deadline) {
      std::fprintf(stderr,
                   "tasc set: no run reads %s on domain %d within %.1f s (is `tasc run --dds --dds-commands` "
                   "running with the same --domain/--namespace?)\n",
                   dds::topic_name(o.net, "command").c_str(), o.net.domain_id, o.timeout);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::string client = "tasc-set-" + std::to_string(getpid());
  const std::uint64_t id = static_cast<std::uint64_t>(realtime::monotonic_ns());
  std::vector<std::vector<tasc_msgs_msg_dds__NamedValue_>> storage;
  const auto seq = [&](const dds::NamedValues& v) {
    auto& s = storage.emplace_back();
    for (const auto& [name, value] : v) s.push_back({const_cast<char*>(name.c_str()), value});
    dds_sequence_tasc_msgs_msg_dds__NamedValue_ out{};
    out._buffer = s.data();
    out._length = out._maximum = static_cast<std::uint32_t>(s.size());
    out._release = false;
    return out;
  };
  storage.reserve(5);
  tasc_msgs_msg_dds__Command_ c{};
  c.client = const_cast<char*>(client.c_str());
  c.id = id;
  c.mode = req.mode;
  c.references = seq(req.references);
  c.reference_rates = seq(req.reference_rates);
  c.gains = seq(req.gains);
  c.weights = seq(req.weights);
  c.parameters = seq(req.parameters);
  commands.write(c);
  for (;;) {
    bool done = false, accepted = false;
    std::string reason;
    std::uint64_t cycle = 0;
    replies.take([&](const tasc_msgs_msg_dds__CommandReply_& r) {
      if (r.id != id || client != (r.client ? r.client : "")) return;
      done = true;
      accepted = r.accepted;
      reason = r.reason ? r.reason : "";
      cycle = r.applied_cycle;
    });
    if (done) {
      if (o.json)
        std::printf("%s\n", dds::reply_json(accepted, reason, cycle).c_str());
      else if (accepted)
        std::printf("accepted: applied at cycle %llu\n", static_cast<unsigned long long>(cycle));
      else
        std::printf("rejected: %s\n", reason.c_str());
      return accepted ? 0 : 3;
    }
    if (realtime::monotonic_ns() > deadline) {
      std::fprintf(stderr, "tasc set: no reply on %s within %.1f s\n",
                   dds::topic_name(o.net, "command_reply").c_str(), o.timeout);
      return 1;
    }
    replies.wait(DDS_MSECS(50));
  }
}

}  // namespace

void add_network_options(CLI::App& cmd, dds::NetworkSettings& n) {
  cmd.add_option("--domain", n.domain_id, "DDS domain id")
      ->transform(integer(0, loop::limits::max_dds_domain))
      ->capture_default_str();
  cmd.add_option("--namespace", n.ns, "topic namespace: rt/<namespace>/state, ...")->capture_default_str();
  cmd.add_option("--dds-interface", n.interface,
                 "network interface to use instead of loopback (multicast allowed on it)");
  cmd.add_option("--dds-config", n.config,
                 "Cyclone DDS configuration (XML or file://path) instead of the built-in one (loopback only, "
                 "no multicast)");
}

void add_dds_run_options(CLI::App& run, DdsRunOptions& o) {
  run.add_flag("--dds", o.enabled,
               "publish the state over DDS (rt/<namespace>/state, diagnostics, joint_states; docs/dds.md)");
  add_network_options(run, o.bridge.network);
  run.add_flag("--dds-commands", o.bridge.commands,
               "read rt/<namespace>/command (references, gains, weights, parameters, mode) from the network");
  run.add_option("--dds-reference-span", o.bridge.limits.reference_span,
                 "commanded references stay within the start target +- this many output tolerances")
      ->transform(number(loop::limits::dds_reference_span))
      ->capture_default_str();
  run.add_option("--dds-gain-max", o.bridge.limits.gain_max, "largest commanded K_p, 1/s")
      ->transform(number(loop::limits::gain))
      ->capture_default_str();
  run.add_option("--dds-diagnostics-period", o.bridge.diagnostics_period,
                 "seconds between diagnostics samples (also sent on every change)")
      ->transform(number(loop::limits::dds_diagnostics_period))
      ->capture_default_str();
}

void apply_cell_dds(const loop::CellDds& d, DdsRunOptions& o) {
  if (d.enabled) o.enabled = *d.enabled;
  if (d.commands) o.bridge.commands = *d.commands;
  if (d.domain) o.bridge.network.domain_id = *d.domain;
  if (d.interface) o.bridge.network.interface = *d.interface;
  if (d.ns) o.bridge.network.ns = *d.ns;
  if (d.config) o.bridge.network.config = *d.config;
  if (d.diagnostics_period) o.bridge.diagnostics_period = *d.diagnostics_period;
  if (d.reference_span) o.bridge.limits.reference_span = *d.reference_span;
  if (d.gain_max) o.bridge.limits.gain_max = *d.gain_max;
}

loop::SourceFactory dds_sensor_sources(const DdsRunOptions& o) {
  return dds::measurement_input_factory(o.bridge.network, o.inputs);
}

std::unique_ptr<dds::DdsBridge> make_dds_bridge(const DdsRunOptions& o) {
  if (!o.enabled) {
    if (o.bridge.commands) throw std::invalid_argument("run: --dds-commands needs --dds");
    return nullptr;
  }
  dds::BridgeSettings b = o.bridge;
  b.input_registry = o.inputs;  // the inputs dds_sensor_sources() makes, owned by the hardware
  return std::make_unique<dds::DdsBridge>(b);
}

std::string dds_summary(const dds::DdsBridge& b, const DdsRunOptions& o) {
  if (const std::string e = b.error(); !e.empty()) throw std::runtime_error("the DDS publisher failed: " + e);
  const dds::BridgeStats s = b.stats();
  char line[512];
  std::snprintf(
      line, sizeof line,
      "dds: %s on domain %d: %llu states published, %llu dropped, %llu timed out; %llu diagnostics; "
      "commands %s (%llu accepted, %llu rejected)\n",
      dds::topic_name(o.bridge.network, "state").c_str(), o.bridge.network.domain_id,
      static_cast<unsigned long long>(s.states_published), static_cast<unsigned long long>(s.states_dropped),
      static_cast<unsigned long long>(s.states_timed_out),
      static_cast<unsigned long long>(s.diagnostics_published), o.bridge.commands ? "on" : "off",
      static_cast<unsigned long long>(s.commands_accepted),
      static_cast<unsigned long long>(s.commands_rejected));
  return line;
}

void add_dds_commands(CLI::App& app) {
  auto mo = std::make_shared<MonitorOptions>();
  CLI::App* m = app.add_subcommand("monitor", "show the live state of a `tasc run --dds`");
  add_network_options(*m, mo->net);
  m->add_option("--count", mo->count, "stop after this many states (0: run until interrupted)")
      ->transform(integer(0, kMaxCount, "states"));
  m->add_flag("--json", mo->json,
              "one JSON line per state and per diagnostics sample instead of the live display");
  m->add_flag("--diagnostics", mo->diagnostics_only, "print the first diagnostics sample as JSON and exit");
  m->add_flag("--latency", mo->latency,
              "measure publish -> take latency over --count states, print min/median/p99/max as JSON");
  m->add_option("--timeout", mo->timeout, "give up after this many seconds without data (0: never)")
      ->transform(number(kTimeout))
      ->capture_default_str();
  m->add_option("--refresh", mo->refresh, "seconds between redraws of the live display")
      ->transform(number(kRefresh))
      ->capture_default_str();
  m->callback([mo] {
    if (mo->latency && mo->count <= 0) throw CLI::ValidationError("--latency", "needs --count N");
    const int rc = monitor(*mo);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });

  auto so = std::make_shared<SetOptions>();
  CLI::App* s =
      app.add_subcommand("set", "send a command to a `tasc run --dds --dds-commands` and print the reply");
  add_network_options(*s, so->net);
  // The values go to the run as given: its limits decide, and its reply says why not.
  s->add_option("--reference", so->references, "y_d target of an output, NAME=VALUE")
      ->transform(named_any_number());
  s->add_option("--reference-rate", so->rates,
                "max |ydot_d| of an output's reference, NAME=VALUE (inf: step)")
      ->transform(named_any_number());
  s->add_option("--gain", so->gains, "K_p of an output, NAME=VALUE")->transform(named_any_number());
  s->add_option("--weight", so->weights, "constraint weight of an output, NAME=VALUE (0: off)")
      ->transform(named_any_number());
  s->add_option("--parameter", so->parameters, "tunable task parameter, NAME=VALUE")
      ->transform(named_any_number());
  s->add_option("--mode", so->mode, "run, hold (drives zero) or stop (drives zero, the run ends)")
      ->check(CLI::IsMember({"run", "hold", "stop"}));
  s->add_option("--raw-mode", so->raw_mode, "send this mode number as is (tests of the validation)")
      ->transform(integer(0, 255))
      ->group("");
  s->add_option("--timeout", so->timeout, "seconds to wait for the run and its reply")
      ->transform(number(kSetTimeout))
      ->capture_default_str();
  s->add_flag("--json", so->json, "print the reply as JSON");
  s->callback([so] {
    const int rc = set(*so);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace tasc::cli
