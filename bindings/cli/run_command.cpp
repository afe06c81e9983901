#include "run_command.hpp"

#include "options.hpp"

#if TASC_CLI_DDS
#include "dds_commands.hpp"
#endif

#include <tasc/json.hpp>
#include <tasc/loop/cell_config.hpp>
#include <tasc/loop/simulation.hpp>
#include <tasc/task.hpp>

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#ifndef TASC_PLOT_SCRIPT
#define TASC_PLOT_SCRIPT ""
#endif
#ifndef TASC_PYTHON
#define TASC_PYTHON "/usr/bin/python3"
#endif

namespace tasc::cli {

namespace {

// The plotting script: the installed package's copy next to an installed `tasc`
// (<prefix>/bin/../TASC_INSTALLED_PLOT_SCRIPT), else the source tree's.
std::string plot_script() {
#ifdef TASC_INSTALLED_PLOT_SCRIPT
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / TASC_INSTALLED_PLOT_SCRIPT;
    if (std::filesystem::exists(installed, ec)) return installed.string();
  }
#endif
  return TASC_PLOT_SCRIPT;
}

// SIGTERM / SIGINT: the handler counts the request and keeps the first signal's number,
// nothing else (lock-free atomics); the loop reads them at its cycle boundary (stop.hpp).
std::atomic<int> g_stop_requests{0}, g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int signo) {
  int none = 0;
  g_stop_signal.compare_exchange_strong(none, signo);
  g_stop_requests.fetch_add(1);
}

void catch_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

// Exit codes of `tasc run` (docs/cli.md, the footer of `tasc run --help`).
constexpr int kRcConverged = 0, kRcNotConverged = 1, kRcNotStarted = 3, kRcStopped = 4, kRcStopFailed = 5;

const char* const kRunFooter =
    "Exit status: 0 converged; 1 not converged (or a hardware or run error); 2 bad input; 3 did not\n"
    "start, nothing moved (the start move not confirmed, or --require-rt and the real-time set-up not\n"
    "granted); 4 stopped by request (SIGTERM, SIGINT, `tasc set --mode stop`), the stop sequence\n"
    "completed; 5 stopped by request, the stop sequence did NOT complete.\n"
    "Signals: the first SIGTERM / SIGINT ramps the commands to zero within --stop-ramp (or quick stop\n"
    "with --stop-quick), then the drives' stop sequence; run.csv and the summary up to the stop. A\n"
    "second one: quick stop at once.";

// Before real drives move to the start pose (not with --yes): the plan on stderr, "yes" on
// stdin to go on; EOF, anything else, or stdin not a terminal: no.
bool ask_to_move(const std::string& plan) {
  std::fprintf(stderr, "%s", plan.c_str());
  if (::isatty(0) != 1) {
    std::fprintf(stderr,
                 "tasc run: the drives are about to move to the start pose, but stdin is not a terminal to "
                 "confirm it: pass --yes to move them without asking\n");
    return false;
  }
  std::fprintf(stderr, "move the drives? type 'yes' to go on: ");
  std::fflush(stderr);
  std::string line;
  return static_cast<bool>(std::getline(std::cin, line)) && line == "yes";
}

struct RunOptions {
  loop::RunSettings settings;
  std::string out = "out/run";
  bool json = false;
  bool plots = true;
  bool fast = false;
  std::string overrun = "skip";
  int cpu = realtime::kLastCpu;
  bool no_mlock = false;
  WorldOptions world;
  bool yes = false;
  std::vector<std::string> gains;
  std::vector<std::string> max_velocity, max_acceleration;  // per actuator, NAME=VALUE
  std::string config;  // --config: the cell file, applied before the options given
  /// start.confirm of a cell file (false: no question before the start move, `--yes`); the
  /// question itself is RunSettings::confirm_start_move's.
  bool confirm_start = true;
#if TASC_CLI_DDS
  DdsRunOptions dds;
#endif
};

/// A cell file's values onto the options (its settings replace o.settings; the face's own
/// fields where given).
void apply_cell(const loop::CellConfig& c, RunOptions& o) {
  o.settings = c.settings;
  if (c.paced) o.fast = !*c.paced;
  o.overrun = c.settings.overrun == realtime::OverrunPolicy::immediate ? "immediate" : "skip";
  o.cpu = c.settings.rt.cpu;
  o.no_mlock = !c.settings.rt.lock_memory;
  if (c.logging.level) loop::set_log_level(*c.logging.level);
  if (c.logging.out) o.out = *c.logging.out;
  if (c.logging.plots) o.plots = *c.logging.plots;
  if (c.logging.json) o.json = *c.logging.json;
  if (c.confirm_start) o.confirm_start = *c.confirm_start;
#if TASC_CLI_DDS
  apply_cell_dds(c.dds, o.dds);
#else
  if (c.dds.enabled.value_or(false))
    throw std::invalid_argument(c.error_prefix("dds.enabled") +
                                "this build of tasc has no DDS (tasc-static)");
#endif
}

/// --config: the file over the defaults, then every option given on the command line over
/// the file (CLI11 runs each given option's conversion again, now onto the file's values).
/// Named values (--gain, --teach, --uncertainty) override the file's of the same name;
/// --blackout and --estimate replace the file's list; --hal the file's hardware.
void apply_config(CLI::App& cmd, const RunOptions& defaults, RunOptions& o) {
  if (o.config.empty()) return;
  const std::string path = o.config;
  o = defaults;
  apply_cell(loop::load_cell_config(path, defaults.settings), o);
  o.config = path;
  for (CLI::Option* opt : cmd.get_options())
    if (opt->count() > 0) opt->run_callback();
  if (CLI::App* top = cmd.get_parent())  // `tasc --log-level LEVEL run ...`
    for (CLI::Option* opt : top->get_options())
      if (opt->count() > 0 && opt->check_lname("log-level") && cmd.count("--log-level") == 0)
        opt->run_callback();
  if (cmd.count("--hal") > 0) o.settings.hal.reset();
  if (cmd.count("--blackout") > 0) o.settings.blackouts.clear();
  if (cmd.count("--sensor-timing") > 0) o.settings.sensor_timing.clear();
}

int run(RunOptions& o) {
  // The texts passed the validators of add_run_command (options.hpp).
  // Over a cell file's values of the same name (the first of a name given twice on the line).
  apply_world_options(o.world, o.settings);
  std::map<std::string, double> gains;
  for (const auto& g : o.gains) gains.insert(split_named(g));
  for (const auto& [k, v] : gains) o.settings.gains[k] = v;
  for (const auto& [texts, velocity] :
       {std::pair{&o.max_velocity, true}, std::pair{&o.max_acceleration, false}}) {
    std::map<std::string, double> given;
    for (const auto& t : *texts) given.insert(split_named(t));
    for (const auto& [k, v] : given)
      (velocity ? o.settings.limits.actuators[k].velocity : o.settings.limits.actuators[k].acceleration) = v;
  }
  o.settings.realtime = !o.fast;
  o.settings.overrun =
      o.overrun == "immediate" ? realtime::OverrunPolicy::immediate : realtime::OverrunPolicy::skip;
  o.settings.rt.cpu = o.cpu;
  o.settings.rt.lock_memory = !o.no_mlock;
  loop::validate(o.settings, loop::SettingNames::options);  // the checks across options
  if (!o.json) {
    std::printf("tasc run: task %s, %.0f Hz, %.1f s simulated %s, disturbance %.4g, seed %llu\n",
                o.settings.task.c_str(), o.settings.rate, o.settings.seconds,
                o.fast ? "as fast as possible (--fast)" : "in real time", o.settings.disturbance,
                static_cast<unsigned long long>(o.settings.seed));
    if (!o.settings.hal_config.empty()) std::printf("hardware: %s\n", o.settings.hal_config.c_str());
    std::fflush(stdout);
  }
#if TASC_CLI_DDS
  const auto bridge = make_dds_bridge(o.dds);
  o.settings.telemetry = bridge.get();
  o.settings.sensor_sources = dds_sensor_sources(o.dds);
#endif
  catch_stop_signals();
  o.settings.stop_requests = &g_stop_requests;
  o.settings.stop_signal = &g_stop_signal;
  if (!o.yes && o.confirm_start) o.settings.confirm_start_move = ask_to_move;
  loop::RunResult r;
  try {
    r = loop::run_simulation(o.settings);
  } catch (const loop::RunNotStarted& e) {
    std::fprintf(stderr, "tasc: %s%s\n", e.what(),
                 e.stop_sequence_ok ? "" : "; the hardware's stop sequence did NOT complete");
    if (e.reason != loop::RunNotStarted::Reason::stop_requested) return kRcNotStarted;
    return e.stop_sequence_ok ? kRcStopped : kRcStopFailed;
  }
#if TASC_CLI_DDS
  const std::string dds_line = bridge ? dds_summary(*bridge, o.dds) : "";
#else
  const std::string dds_line;  // this build has no DDS (tasc-static)
#endif
  std::filesystem::create_directories(o.out);
  const std::string csv = (std::filesystem::path(o.out) / "run.csv").string();
  loop::write_csv(r, csv);
  std::string plot_status = "plots skipped (--no-plots)";
  if (o.plots) {
    const std::string script = plot_script();
    if (script.empty() || !std::filesystem::exists(script)) {
      plot_status = "plots NOT made: plotting script not found at '" + script + "'";
    } else {
      const std::string cmd = std::string(TASC_PYTHON) + " '" + script + "' '" + csv + "' '" + o.out +
                              "' --task " + r.task + (o.json ? " >/dev/null" : "");
      std::fflush(stdout);  // our lines first, then the plotter's
      const int rc = std::system(cmd.c_str());
      plot_status = rc == 0 ? "plots: " + o.out + "/fig4_outputs.png, " + o.out + "/fig5_cart.png"
                            : "plots NOT made: '" + cmd + "' failed";
    }
  }
  if (o.json) {
    std::printf("%s\n", loop::summary_json(r).c_str());
  } else {
    std::printf("%s", loop::summary_text(r).c_str());
    std::printf("time series: %s (%zu rows)\n%s\n", csv.c_str(), r.rows(), plot_status.c_str());
    std::printf("%s", loop::timing_text(r).c_str());
  }
  std::fprintf(o.json ? stderr : stdout, "%s", dds_line.c_str());
  if (r.stop.requested) return r.hardware.stop_sequence_ok ? kRcStopped : kRcStopFailed;
  return r.converged ? kRcConverged : kRcNotConverged;
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run", "run a task's closed loop on the built-in simulated robot (or --hal hardware)");
  cmd->add_option("--config", o->config,
                  "cell file (YAML, docs/cell-config.md): task, hardware, rates, real-time, gains, DDS, "
                  "logging in one file; the options given here override it");
  namespace lim = loop::limits;
  cmd->add_option("--task", o->settings.task, "compiled task")->capture_default_str();
  cmd->add_option("--seconds", o->settings.seconds,
                  "simulated time, s (--seconds x --rate at most 1e9 cycles)")
      ->transform(number(lim::seconds))
      ->capture_default_str();
  cmd->add_option("--rate", o->settings.rate, "control rate, Hz")
      ->transform(number(lim::rate))
      ->capture_default_str();
  o->settings.progress_interval = 1.0;
  cmd->add_option("--progress", o->settings.progress_interval,
                  "seconds of simulated time between progress lines on stderr (0: none)")
      ->transform(number(lim::progress))
      ->capture_default_str();
  cmd->add_option("--log-rate", o->settings.log_rate,
                  "rows per second in the time series, at most --rate (--seconds x --log-rate at most 250000 "
                  "rows)")
      ->transform(number(lim::log_rate))
      ->capture_default_str();
  add_world_options(*cmd, o->settings, o->world);
  cmd->add_option("--estimate", o->settings.estimate, "estimated chi_u groups/coordinates, or 'none'")
      ->capture_default_str();
  cmd->add_option("--gain", o->gains, "K_p of an output, NAME=VALUE (default 2 1/s)")
      ->transform(named_number(lim::gain));
  cmd->add_option("--max-joint-velocity", o->settings.limits.joint_velocity,
                  "velocity limit of every joint, rad/s (the commands are scaled together to keep within it)")
      ->transform(number(lim::max_velocity))
      ->capture_default_str();
  cmd->add_option("--max-joint-acceleration", o->settings.limits.joint_acceleration,
                  "acceleration limit of every joint's command, rad/s^2")
      ->transform(number(lim::max_acceleration))
      ->capture_default_str();
  cmd->add_option("--max-wheel-velocity", o->settings.limits.wheel_velocity,
                  "velocity limit of the cart's wheels, rad/s")
      ->transform(number(lim::max_velocity))
      ->capture_default_str();
  cmd->add_option("--max-wheel-acceleration", o->settings.limits.wheel_acceleration,
                  "acceleration limit of the cart's wheels' commands, rad/s^2")
      ->transform(number(lim::max_acceleration))
      ->capture_default_str();
  cmd->add_option("--max-velocity", o->max_velocity,
                  "velocity limit of one actuator, NAME=VALUE rad/s (a joint by its coordinate, e.g. arm.q1; "
                  "wheel.left, wheel.right)")
      ->transform(named_number(lim::max_velocity));
  cmd->add_option("--max-acceleration", o->max_acceleration,
                  "acceleration limit of one actuator, NAME=VALUE rad/s^2")
      ->transform(named_number(lim::max_acceleration));
  cmd->add_option("--out", o->out, "output folder (run.csv, fig4_outputs.png, fig5_cart.png)")
      ->capture_default_str();
  cmd->add_flag("--fast", o->fast,
                "run the simulated time as fast as possible instead of paced in real time at --rate");
  cmd->add_option("--overrun", o->overrun,
                  "after a cycle that overran its period: 'skip' to the next period start, or start the "
                  "next cycle 'immediate'ly")
      ->check(CLI::IsMember({"skip", "immediate"}))
      ->capture_default_str();
  cmd->add_option("--priority", o->settings.rt.priority, "SCHED_FIFO priority of the cycle thread (0: none)")
      ->transform(integer(0, lim::max_priority))
      ->capture_default_str();
  cmd->add_option("--cpu", o->cpu, "CPU of the cycle thread (-1: any, default: the last CPU allowed)")
      ->transform(integer(-1, lim::max_cpu));
  cmd->add_flag("--no-mlock", o->no_mlock, "do not lock the process's memory (mlockall)");
  cmd->add_option("--watchdog", o->settings.watchdog_deadline,
                  "deadline of one HAL read or write, seconds, after which the drives get zero (0: off)")
      ->transform(number(lim::watchdog))
      ->capture_default_str();
  cmd->add_option("--ring-capacity", o->settings.ring_capacity,
                  "records from the cycle to the logging thread (rounded up to a power of two)")
      ->transform(integer(static_cast<long long>(lim::min_ring_capacity),
                          static_cast<long long>(lim::max_ring_capacity), "records"))
      ->capture_default_str();
  cmd->add_option("--hal", o->settings.hal_config,
                  "hardware configuration file (YAML, docs/hal.md): drive the robot through its backend "
                  "(e.g. CiA 402 drives over SocketCAN) instead of the built-in simulation");
  cmd->add_option("--stop-ramp", o->settings.stop.ramp_seconds,
                  "on SIGTERM / SIGINT: the commands ramp linearly to zero within this, s (0: zero at once); "
                  "then the drives' stop sequence")
      ->transform(number(lim::stop_ramp))
      ->capture_default_str();
  cmd->add_flag("--stop-quick", o->settings.stop.quick_stop,
                "on SIGTERM / SIGINT: quick stop at once instead of the ramp");
  cmd->add_flag("--yes", o->yes,
                "move real drives to the start pose without asking (else the plan is printed and 'yes' "
                "read from the terminal)");
  cmd->add_flag("--require-rt", o->settings.require_rt,
                "refuse to start unless SCHED_FIFO and the memory lock are granted (before any drive is "
                "enabled)");
  cmd->add_flag("--json", o->json, "print the summary as one JSON object");
#if TASC_CLI_DDS
  add_dds_run_options(*cmd, o->dds);
#endif
  cmd->add_flag("!--no-plots", o->plots, "do not draw the plots");
  cmd->footer(kRunFooter);
  auto defaults = std::make_shared<const RunOptions>(*o);
  cmd->callback([o, defaults, cmd] {
    try {
      apply_config(*cmd, *defaults, *o);
    } catch (const hal::ConfigError& e) {
      std::cerr << e.what() << "\n";
      throw CLI::RuntimeError(2);
    }
    const int rc = run(*o);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

namespace {

struct ConfigCheckOptions {
  std::string file;
  bool json = false;
};

/// `tasc config check FILE`: the cell file, its hardware and the task's binding, as a run
/// checks them before it moves anything; no bus is opened.
int config_check(const ConfigCheckOptions& c, const RunOptions& defaults) {
  json::Json j;
  j["file"] = c.file;
  try {
    const loop::CellConfig cell = loop::load_cell_config(c.file, defaults.settings);
    RunOptions o = defaults;
    apply_cell(cell, o);
    o.settings.realtime = !o.fast;
#if TASC_CLI_DDS
    o.settings.sensor_sources = dds_sensor_sources(o.dds);  // made by a run, not by the check
#endif
    const loop::CellCheck r = loop::check_cell(o.settings, &cell);
    const std::string hal = r.hal == "built-in" ? r.backend : r.backend + " (" + r.hal + ")";
    if (c.json) {
      j["ok"] = true;
      j["task"] = r.task;
      j["rate"] = r.rate;
      j["backend"] = r.backend;
      j["hal"] = r.hal;
      j["drives"] = r.drives;
      j["measurements_bound"] = r.measurements_bound;
      j["not_checked"] = r.not_checked;
      std::printf("%s\n", json::line(j).c_str());
    } else {
      std::printf("%s: ok (task %s, %g Hz, hal %s, %d measurements bound)\n", c.file.c_str(), r.task.c_str(),
                  r.rate, hal.c_str(), r.measurements_bound);
      for (const auto& n : r.not_checked) std::printf("  not checked: %s\n", n.c_str());
    }
    return 0;
  } catch (const std::exception& e) {  // hal::ConfigError, std::invalid_argument
    if (c.json) {
      j["ok"] = false;
      j["error"] = e.what();
      std::printf("%s\n", json::line(j).c_str());
    } else {
      std::fprintf(stderr, "%s\n", e.what());
    }
    return 2;
  }
}

}  // namespace

void add_config_command(CLI::App& app) {
  CLI::App* config = app.add_subcommand("config", "cell files (docs/cell-config.md)");
  auto c = std::make_shared<ConfigCheckOptions>();
  CLI::App* check = config->add_subcommand(
      "check",
      "validate a cell file, its hardware file and the task's binding without running (no bus opened)");
  check->add_option("file", c->file, "the cell file")->required();
  check->add_flag("--json", c->json, "print the result as one JSON object");
  auto defaults = std::make_shared<const RunOptions>();
  check->callback([c, defaults] {
    const int rc = config_check(*c, *defaults);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace tasc::cli
