// tasc-bench-latency: wake-up latency of the tasc periodic loop at 1 kHz, running the real
// RoSta kernel cycle (TaskKernel<Rosta>::step) every period, against cyclictest (Debian
// rt-tests) at the same period, both running AT THE SAME TIME on the same machine.
//
// The loop is tasc::realtime::PeriodicRunner (kernel/include/tasc/realtime/: absolute
// clock_nanosleep schedule, SCHED_FIFO, CPU affinity, mlockall, watchdog) when this build
// has it, else a loop written here with the same schedule (clock_nanosleep(CLOCK_MONOTONIC,
// TIMER_ABSTIME), SCHED_FIFO, pinned, mlockall); --loop own selects the latter anyway.
// Wake-up latency is what both tools define it as: the time clock_gettime(CLOCK_MONOTONIC)
// reads right after the absolute sleep returns, minus the scheduled wake-up time. Each
// cycle's latency and step time go into preallocated arrays (exact percentiles).
//
// cyclictest is started first, as `cyclictest -m -p PRIO -i 1000 -l CYCLES -a CPU -N -v`
// (mlockall, SCHED_FIFO PRIO, 1000 us interval, one thread pinned to CPU, every sample in
// nanoseconds on stdout), then the tasc loop for the same number of periods. By default the
// tasc loop runs on the last CPU and cyclictest on CPU 0, so that neither delays the other,
// both at SCHED_FIFO 80; then (--phases 2, the default) the same again with the two CPUs
// swapped, so that each tool spends the same time on each CPU (the CPUs of a shared VM are
// not equally disturbed); the goal is judged on both phases' samples together. What each
// was granted is printed (cyclictest's thread is looked up in /proc while it runs). The
// runner's I/O watchdog is off (no HAL I/O here; its unpinned FIFO thread would also wake
// on cyclictest's CPU).
//
// Goal: tasc's p99 wake-up latency within 1.2x of cyclictest's. The exit code is 0 whether
// or not it is met; non-zero only if the loop could not run.
//
// Options: --seconds S per phase (default 60), --phases 1|2 (2), --priority P (80), --cpu N
// (tasc in phase 1; default the last), --cyclictest-cpu N (default 0), --cyclictest PATH
// (default: cyclictest from PATH; "none" skips it), --loop runner|own, --json FILE (or
// TASC_BENCH_JSON=FILE).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench_support.hpp"
#include "cycle_timing.hpp"
#include "rosta_scene.hpp"
#if TASC_BENCH_HAVE_RUNNER
#include <tasc/realtime/periodic_runner.hpp>
#endif

#include <dirent.h>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace {

using namespace tasc;
using namespace tasc::bench;

constexpr std::int64_t kPeriodNs = 1'000'000;  // 1 kHz
constexpr double kDt = 1e-3;

struct Options {
  int seconds = 60;
  int priority = 80;
  int cpu = -1;  // -1: the last CPU
  int cyclictest_cpu = 0;
  std::string cyclictest = "cyclictest";
  std::string loop = "runner";
  int phases = 2;  // 2: the second phase swaps the two CPUs
  std::string json_path;
};

// ---------------------------------------------------------------------- the tasc loop

struct LoopResult {
  std::string implementation;
  std::string scheduling;  // what was granted
  bool fifo = false;
  std::vector<double> latency_ns, step_ns;
  std::uint64_t cycles = 0, overruns = 0, missed_periods = 0, kernel_faults = 0;
  std::string runner_summary;  // PeriodicRunner's own histogram summary, for comparison
};

// One cycle of the kernel on the next point of the path.
struct KernelCycle {
  const RostaPath& path;
  RostaKernel kernel{RostaPath::settings(false)};
  RostaKernel::VectorA command = RostaKernel::VectorA::Zero();
  std::size_t k = 0;
  std::uint64_t faults = 0;
  explicit KernelCycle(const RostaPath& p) : path(p) { path.start(kernel); }
  void step() {
    const auto r = kernel.step(path.inputs[k], kDt, command);
    k = (k + 1) % path.size();
    faults += r.faults != 0;
  }
};

#if TASC_BENCH_HAVE_RUNNER
struct RunnerApp {
  struct State {
    std::int64_t latency_ns = 0;
  };
  KernelCycle& cycle;
  std::vector<double>& latency;
  std::vector<double>& step;
  std::atomic<bool> zero{false};
  bool read(const realtime::CycleTiming&) { return true; }  // the inputs come from the path
  void compute(const realtime::CycleTiming& t) {
    const std::int64_t s = realtime::monotonic_ns();
    cycle.step();
    const std::int64_t e = realtime::monotonic_ns();
    if (t.cycle < latency.size()) {
      latency[t.cycle] = static_cast<double>(t.latency_ns);
      step[t.cycle] = static_cast<double>(e - s);
    }
  }
  bool write(const realtime::CycleTiming& t) {
    if (t.faults || zero.load(std::memory_order_relaxed)) cycle.command.setZero();
    benchmark::DoNotOptimize(cycle.command.data());
    return true;
  }
  void command_zero() { zero.store(true, std::memory_order_relaxed); }
  void snapshot(const realtime::CycleTiming& t, State& s) { s.latency_ns = t.latency_ns; }
};

LoopResult run_with_runner(const RostaPath& path, const Options& o, std::uint64_t cycles, int cpu) {
  LoopResult r;
  r.implementation = "tasc::realtime::PeriodicRunner";
  r.latency_ns.assign(cycles, -1.0);
  r.step_ns.assign(cycles, -1.0);
  KernelCycle cycle(path);
  RunnerApp app{cycle, r.latency_ns, r.step_ns};
  realtime::RunnerSettings s;
  s.period_ns = kPeriodNs;
  s.cycles = cycles;
  s.ring_capacity = 64;
  // No HAL I/O to watch here, and the watchdog's SCHED_FIFO (priority + 1) thread, not
  // pinned, would also wake on cyclictest's CPU and delay it: off.
  s.io_deadline_ns = 0;
  s.rt.priority = o.priority;
  s.rt.cpu = cpu;
  realtime::PeriodicRunner<RunnerApp> runner(app, s);
  const realtime::RunnerReport rep = runner.run();
  r.scheduling = rep.grant.summary();
  r.fifo = rep.grant.scheduler.granted;
  r.cycles = rep.cycles;
  r.overruns = rep.overruns;
  r.missed_periods = rep.missed_periods;
  r.kernel_faults = cycle.faults;
  char buf[256];
  std::snprintf(buf, sizeof buf, "runner histogram: median %lld, p99 %lld, p99.9 %lld, max %lld ns",
                static_cast<long long>(rep.latency.median), static_cast<long long>(rep.latency.p99),
                static_cast<long long>(rep.latency.p999), static_cast<long long>(rep.latency.max));
  r.runner_summary = buf;
  return r;
}
#endif

void sleep_until(std::int64_t ns) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// The same schedule written out: period k wakes at t0 + k T; a cycle ending after its
// period's end is an overrun, and the periods it covered are skipped (as the runner's
// default policy does).
LoopResult run_own_loop(const RostaPath& path, const Options& o, std::uint64_t cycles, int cpu, int ncpus) {
  LoopResult r;
  r.implementation = "clock_nanosleep loop in bench_latency.cpp";
  r.latency_ns.assign(cycles, -1.0);
  r.step_ns.assign(cycles, -1.0);
  KernelCycle cycle(path);
  const Scheduling granted = request_realtime(o.priority, cpu, true);
  r.scheduling = granted.describe();
  r.fifo = granted.fifo;
  const std::int64_t t0 = monotonic_ns() + kPeriodNs;
  std::uint64_t k = 0;
  for (std::uint64_t c = 0; c < cycles; ++c) {
    const std::int64_t scheduled = t0 + static_cast<std::int64_t>(k) * kPeriodNs;
    sleep_until(scheduled);
    const std::int64_t start = monotonic_ns();
    cycle.step();
    const std::int64_t end = monotonic_ns();
    r.latency_ns[c] = static_cast<double>(start - scheduled);
    r.step_ns[c] = static_cast<double>(end - start);
    ++k;
    if (end > scheduled + kPeriodNs) {
      ++r.overruns;
      const auto next = static_cast<std::uint64_t>((end - t0) / kPeriodNs) + 1;
      r.missed_periods += next - k;
      k = next;
    }
    r.cycles = c + 1;
  }
  release_realtime(granted, ncpus);
  r.kernel_faults = cycle.faults;
  return r;
}

// ------------------------------------------------------------------------ cyclictest

struct Cyclictest {
  bool ran = false;
  std::string command, error, scheduling, output_path;
  int exit_code = -1;
  pid_t pid = -1;
  std::vector<double> latency_ns;
};

bool start_cyclictest(Cyclictest& ct, const Options& o, std::uint64_t cycles, int cpu) {
  char path[] = "/tmp/tasc-cyclictest-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) {
    ct.error = "cannot create a temporary file";
    return false;
  }
  ct.output_path = path;
  const std::vector<std::string> args = {o.cyclictest, "-m",
                                         "-p",         std::to_string(o.priority),
                                         "-i",         "1000",
                                         "-l",         std::to_string(cycles),
                                         "-a",         std::to_string(cpu),
                                         "-N",         "-v"};
  for (const std::string& a : args) ct.command += (ct.command.empty() ? "" : " ") + a;
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fd, 1);
  posix_spawn_file_actions_adddup2(&fa, fd, 2);
  posix_spawn_file_actions_addclose(&fa, fd);
  const int rc = posix_spawnp(&ct.pid, o.cyclictest.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(fd);
  if (rc != 0) {
    ct.error = std::string("cannot start ") + o.cyclictest + ": " + std::strerror(rc);
    ct.pid = -1;
    return false;
  }
  return true;
}

// The scheduling of cyclictest's measuring thread(s), read from /proc while it runs.
std::string cyclictest_scheduling(pid_t pid) {
  std::string out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return "unknown (no /proc entry)";
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    const pid_t tid = std::atoi(e->d_name);
    const int policy = sched_getscheduler(tid);
    sched_param p{};
    sched_getparam(tid, &p);
    cpu_set_t set;
    CPU_ZERO(&set);
    std::string cpus;
    if (sched_getaffinity(tid, sizeof(set), &set) == 0)
      for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) cpus += (cpus.empty() ? "" : ",") + std::to_string(c);
    if (policy != SCHED_FIFO && policy != SCHED_RR) continue;  // the main thread
    out += (out.empty() ? "" : "; ") + std::string(policy == SCHED_FIFO ? "SCHED_FIFO " : "SCHED_RR ") +
           std::to_string(p.sched_priority) + ", CPU " + cpus;
  }
  closedir(d);
  return out.empty() ? "no SCHED_FIFO thread seen (not granted, or not started yet)" : out;
}

void finish_cyclictest(Cyclictest& ct) {
  int status = 0;
  if (waitpid(ct.pid, &status, 0) == ct.pid) ct.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(ct.output_path);
  std::string line;
  const std::regex sample(R"(^\s*0:\s*\d+:\s*(-?\d+)\s*$)");
  std::smatch m;
  std::string other;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, sample))
      ct.latency_ns.push_back(std::stod(m[1].str()));
    else if (line.find("arn") != std::string::npos || line.find("rror") != std::string::npos ||
             line.find("nable") != std::string::npos)
      other += (other.empty() ? "" : " | ") + line;
  }
  std::remove(ct.output_path.c_str());
  ct.ran = ct.exit_code == 0 && !ct.latency_ns.empty();
  if (!ct.ran && ct.error.empty()) ct.error = "cyclictest exited with " + std::to_string(ct.exit_code);
  if (!other.empty()) ct.error += (ct.error.empty() ? "" : "; ") + other;
}

void print_row(const char* label, const Distribution& d) {
  std::printf("  %-34s %9.1f %9.1f %9.1f %9.1f %10.1f us   (%zu samples)\n", label, d.min / 1e3,
              d.median / 1e3, d.p99 / 1e3, d.p999 / 1e3, d.max / 1e3, d.n);
}

void write_distribution(std::ostream& out, const Distribution& d) {
  out << "{\"n\": " << d.n << ", \"min\": " << json_number(d.min) << ", \"median\": " << json_number(d.median)
      << ", \"p99\": " << json_number(d.p99) << ", \"p99_9\": " << json_number(d.p999)
      << ", \"max\": " << json_number(d.max) << ", \"mean\": " << json_number(d.mean) << "}";
}

std::vector<double> valid(const std::vector<double>& v) {
  std::vector<double> out;
  out.reserve(v.size());
  for (double x : v)
    if (x >= 0) out.push_back(x);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const char* env = std::getenv("TASC_BENCH_JSON")) o.json_path = env;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "tasc-bench-latency: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--seconds")
      o.seconds = std::atoi(value().c_str());
    else if (a == "--priority")
      o.priority = std::atoi(value().c_str());
    else if (a == "--cpu")
      o.cpu = std::atoi(value().c_str());
    else if (a == "--cyclictest-cpu")
      o.cyclictest_cpu = std::atoi(value().c_str());
    else if (a == "--cyclictest")
      o.cyclictest = value();
    else if (a == "--loop")
      o.loop = value();
    else if (a == "--phases")
      o.phases = std::atoi(value().c_str());
    else if (a == "--json")
      o.json_path = value();
    else if (a == "--help" || a == "-h") {
      std::printf(
          "tasc-bench-latency: wake-up latency of the tasc 1 kHz loop (RoSta kernel step each period) and "
          "of\n"
          "cyclictest, at the same time\n"
          "  --seconds S (60)  --priority P (80)  --cpu N (tasc, default the last CPU)  --cyclictest-cpu N "
          "(0)\n"
          "  --cyclictest PATH|none  --loop runner|own  --phases 1|2 (2: a second run with the CPUs "
          "swapped)\n"
          "  --json FILE\n");
      return 0;
    } else {
      std::fprintf(stderr, "tasc-bench-latency: unknown option %s (see --help)\n", a.c_str());
      return 2;
    }
  }
#if !TASC_BENCH_HAVE_RUNNER
  o.loop = "own";
#endif
  if (o.seconds <= 0 || (o.loop != "runner" && o.loop != "own") || o.phases < 1 || o.phases > 2) {
    std::fprintf(stderr, "tasc-bench-latency: bad --seconds, --loop or --phases\n");
    return 2;
  }
  const int ncpus = online_cpus();
  const int cpu = o.cpu >= 0 ? o.cpu : ncpus - 1;
  if (ncpus < 2) o.cyclictest_cpu = 0;
  const auto cycles = static_cast<std::uint64_t>(o.seconds) * 1000;
  const std::string cpu_name = cpu_model();
  const double load_start = load_average();

  RostaPath path;
  try {
    path = make_rosta_path();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tasc-bench-latency: set-up failed: %s\n", e.what());
    return 1;
  }

  // Phase 1: tasc on `cpu`, cyclictest on `cyclictest_cpu`; phase 2 swaps them, so that
  // each tool spends the same time on each CPU (the CPUs of a shared VM are not equally
  // disturbed). Both phases run both tools at the same time for the full length.
  struct Phase {
    int tasc_cpu = 0, cyclictest_cpu = 0;
    LoopResult loop;
    Cyclictest ct;
    bool with_cyclictest = false;
    Distribution dl, dc, ds;
    double ratio = -1;
  };
  std::vector<Phase> phases(static_cast<std::size_t>(ncpus < 2 || cpu == o.cyclictest_cpu ? 1 : o.phases));
  std::vector<double> all_tasc, all_ct, all_step;
  bool all_cycles = true, all_ct_ran = true;
  for (std::size_t n = 0; n < phases.size(); ++n) {
    Phase& ph = phases[n];
    ph.tasc_cpu = n == 0 ? cpu : o.cyclictest_cpu;
    ph.cyclictest_cpu = n == 0 ? o.cyclictest_cpu : cpu;
    ph.with_cyclictest = o.cyclictest != "none" && start_cyclictest(ph.ct, o, cycles, ph.cyclictest_cpu);
    if (ph.with_cyclictest) {
      timespec pause{0, 300'000'000};  // let it lock its memory and start its thread
      nanosleep(&pause, nullptr);
      ph.ct.scheduling = cyclictest_scheduling(ph.ct.pid);
    }
    std::printf("tasc-bench-latency: phase %zu of %zu, %d s at 1 kHz, tasc on CPU %d", n + 1, phases.size(),
                o.seconds, ph.tasc_cpu);
    if (ph.with_cyclictest)
      std::printf(", at the same time: %s\n", ph.ct.command.c_str());
    else
      std::printf(" (cyclictest not run%s%s)\n", ph.ct.error.empty() ? "" : ": ", ph.ct.error.c_str());
    std::fflush(stdout);
    try {
#if TASC_BENCH_HAVE_RUNNER
      if (o.loop == "runner")
        ph.loop = run_with_runner(path, o, cycles, ph.tasc_cpu);
      else
#endif
        ph.loop = run_own_loop(path, o, cycles, ph.tasc_cpu, ncpus);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tasc-bench-latency: the loop failed: %s\n", e.what());
      if (ph.with_cyclictest) {
        kill(ph.ct.pid, SIGTERM);
        finish_cyclictest(ph.ct);
      }
      return 1;
    }
    if (ph.with_cyclictest) finish_cyclictest(ph.ct);
    std::vector<double> lat = valid(ph.loop.latency_ns), step = valid(ph.loop.step_ns);
    all_tasc.insert(all_tasc.end(), lat.begin(), lat.end());
    all_step.insert(all_step.end(), step.begin(), step.end());
    ph.dl = summarize(lat);
    ph.ds = summarize(step);
    if (ph.ct.ran) {
      all_ct.insert(all_ct.end(), ph.ct.latency_ns.begin(), ph.ct.latency_ns.end());
      ph.dc = summarize(ph.ct.latency_ns);
      ph.ratio = ph.dc.p99 > 0 ? ph.dl.p99 / ph.dc.p99 : -1;
    }
    all_cycles = all_cycles && ph.loop.cycles == cycles;
    all_ct_ran = all_ct_ran && ph.ct.ran;
  }
  const double load_end = load_average();
  const Distribution dl = summarize(all_tasc), ds = summarize(all_step);
  Distribution dc;
  if (all_ct_ran) dc = summarize(all_ct);
  const double ratio = all_ct_ran && dc.p99 > 0 ? dl.p99 / dc.p99 : -1;
  const bool pass = ratio >= 0 && ratio <= 1.2;

  std::printf("\nwake-up latency at 1 kHz (%s, %d CPUs, load average %.2f at the start, %.2f at the end):\n",
              cpu_name.c_str(), ncpus, load_start, load_end);
  std::printf("  %-34s %9s %9s %9s %9s %10s\n", "", "min", "median", "p99", "p99.9", "max");
  for (std::size_t n = 0; n < phases.size(); ++n) {
    const Phase& ph = phases[n];
    char label[96];
    std::snprintf(label, sizeof label, "tasc loop, phase %zu (CPU %d)", n + 1, ph.tasc_cpu);
    print_row(label, ph.dl);
    if (ph.ct.ran) {
      std::snprintf(label, sizeof label, "cyclictest, phase %zu (CPU %d)", n + 1, ph.cyclictest_cpu);
      print_row(label, ph.dc);
    }
  }
  if (phases.size() > 1) {
    print_row("tasc loop, both phases", dl);
    if (all_ct_ran) print_row("cyclictest, both phases", dc);
  }
  print_row("tasc step (RoSta, no estimator)", ds);
  for (std::size_t n = 0; n < phases.size(); ++n) {
    const Phase& ph = phases[n];
    std::printf("  phase %zu: tasc loop: %s; granted: %s\n", n + 1, ph.loop.implementation.c_str(),
                ph.loop.scheduling.c_str());
    if (!ph.loop.runner_summary.empty()) std::printf("           %s\n", ph.loop.runner_summary.c_str());
    std::printf(
        "           %llu cycles, %llu overruns, %llu missed periods, %llu cycles with a kernel fault\n",
        static_cast<unsigned long long>(ph.loop.cycles), static_cast<unsigned long long>(ph.loop.overruns),
        static_cast<unsigned long long>(ph.loop.missed_periods),
        static_cast<unsigned long long>(ph.loop.kernel_faults));
    if (ph.with_cyclictest)
      std::printf("           cyclictest: exit %d, %zu samples; granted: %s%s%s\n", ph.ct.exit_code,
                  ph.ct.latency_ns.size(), ph.ct.scheduling.c_str(), ph.ct.error.empty() ? "" : "; ",
                  ph.ct.error.c_str());
    if (ph.ratio >= 0) std::printf("           p99 tasc / cyclictest in this phase: %.2fx\n", ph.ratio);
  }
  std::printf("\ngoals:\n");
  if (ratio >= 0)
    std::printf("  %-38s %10.2fx   goal <= 1.2x: %s\n", "p99 latency tasc / cyclictest", ratio,
                pass ? "PASS" : "MISS");
  else
    std::printf("  %-38s %10s   (cyclictest did not run)\n", "p99 latency tasc / cyclictest", "n/a");

  if (!o.json_path.empty()) {
    const Phase& first = phases.front();
    std::ofstream out(o.json_path);
    out << "{\n  \"context\": {\"nproc\": " << ncpus << ", \"cpu_model\": \"" << json_escape(cpu_name)
        << "\", \"seconds\": " << o.seconds << ", \"phases\": " << phases.size()
        << ", \"period_ns\": " << kPeriodNs << ", \"load_average_start\": " << json_number(load_start)
        << ", \"load_average_end\": " << json_number(load_end) << "},\n";
    std::uint64_t c = 0, ov = 0, mp = 0, kf = 0;
    for (const Phase& ph : phases) {
      c += ph.loop.cycles;
      ov += ph.loop.overruns;
      mp += ph.loop.missed_periods;
      kf += ph.loop.kernel_faults;
    }
    out << "  \"tasc\": {\"implementation\": \"" << json_escape(first.loop.implementation)
        << "\", \"granted\": \"" << json_escape(first.loop.scheduling)
        << "\", \"fifo\": " << (first.loop.fifo ? "true" : "false") << ", \"cycles\": " << c
        << ", \"overruns\": " << ov << ", \"missed_periods\": " << mp << ", \"kernel_faults\": " << kf
        << ", \"latency_ns\": ";
    write_distribution(out, dl);
    out << ", \"step_ns\": ";
    write_distribution(out, ds);
    out << "},\n  \"cyclictest\": {\"ran\": " << (all_ct_ran ? "true" : "false") << ", \"command\": \""
        << json_escape(first.ct.command) << "\", \"granted\": \"" << json_escape(first.ct.scheduling)
        << "\", \"error\": \"" << json_escape(first.ct.error) << "\", \"latency_ns\": ";
    write_distribution(out, dc);
    out << "},\n  \"phases\": [";
    for (std::size_t n = 0; n < phases.size(); ++n) {
      const Phase& ph = phases[n];
      out << (n ? ",\n" : "\n") << "    {\"tasc_cpu\": " << ph.tasc_cpu
          << ", \"cyclictest_cpu\": " << ph.cyclictest_cpu << ", \"tasc_granted\": \""
          << json_escape(ph.loop.scheduling) << "\", \"cyclictest_granted\": \""
          << json_escape(ph.ct.scheduling) << "\", \"overruns\": " << ph.loop.overruns
          << ", \"missed_periods\": " << ph.loop.missed_periods << ", \"tasc_latency_ns\": ";
      write_distribution(out, ph.dl);
      out << ", \"cyclictest_latency_ns\": ";
      write_distribution(out, ph.dc);
      out << ", \"p99_ratio\": " << json_number(ph.ratio) << "}";
    }
    out << "\n  ],\n  \"goals\": {\"p99_tasc_over_cyclictest\": {\"value\": " << json_number(ratio)
        << ", \"goal_max\": 1.2, \"pass\": " << (ratio >= 0 ? (pass ? "true" : "false") : "null")
        << "}}\n}\n";
    if (!out) {
      std::fprintf(stderr, "tasc-bench-latency: cannot write %s\n", o.json_path.c_str());
      return 1;
    }
    std::printf("wrote %s\n", o.json_path.c_str());
  }
  return all_cycles ? 0 : 1;
}
