#include <tasc/realtime/readiness.hpp>
#include <tasc/realtime/rt_setup.hpp>

#include <net/if.h>
#include <pthread.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace tasc::realtime {
namespace {

constexpr int kCapIpcLock = 14;
constexpr int kCapSysNice = 23;

/// The first line of a file, trailing whitespace removed; false if it cannot be read.
bool read_line(const std::string& path, std::string& out) {
  std::ifstream f(path);
  if (!f) return false;
  std::getline(f, out);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ' || out.back() == '\t')) out.pop_back();
  return true;
}

std::string read_all(const std::string& path) {
  std::ifstream f(path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string join(const std::vector<int>& v) {
  std::string s;
  for (int c : v) s += (s.empty() ? "" : ",") + std::to_string(c);
  return s;
}

/// The value of `key=` on the kernel command line, "" if absent.
std::string cmdline_value(const std::string& cmdline, const std::string& key) {
  std::istringstream in(cmdline);
  std::string word;
  while (in >> word)
    if (word.rfind(key + "=", 0) == 0) return word.substr(key.size() + 1);
  return "";
}

std::string limit_text(rlim_t v) {
  return v == RLIM_INFINITY ? "unlimited" : std::to_string(v);
}

Check make(std::string id, Verdict v, std::string summary, std::string fix = "") {
  return Check{std::move(id), v, std::move(summary), v == Verdict::pass ? "" : std::move(fix)};
}

}  // namespace

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::pass: return "pass";
    case Verdict::warn: return "warn";
    case Verdict::fail: return "fail";
  }
  return "?";
}

Verdict worst(const std::vector<Check>& checks) {
  Verdict w = Verdict::pass;
  for (const auto& c : checks) w = std::max(w, c.verdict);
  return w;
}

std::vector<int> parse_cpu_list(const std::string& text) {
  std::vector<int> cpus;
  std::string t;
  for (char ch : text)
    if (ch != ' ' && ch != '\n' && ch != '\t') t += ch;
  if (t.empty()) return cpus;
  const auto bad = [&] { return std::invalid_argument("not a CPU list: '" + text + "'"); };
  std::istringstream in(t);
  std::string part;
  while (std::getline(in, part, ',')) {
    const auto dash = part.find('-');
    const auto num = [&](const std::string& s) {
      if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) throw bad();
      return std::stoi(s);
    };
    const int lo = num(part.substr(0, dash));
    const int hi = dash == std::string::npos ? lo : num(part.substr(dash + 1));
    if (hi < lo || hi - lo > 65536) throw bad();
    for (int c = lo; c <= hi; ++c) cpus.push_back(c);
  }
  return cpus;
}

int control_cpu(const ReadinessTarget& t, const HostPaths& p) {
  if (t.cpu >= 0) return t.cpu;
  std::string online;
  if (read_line(p.sys + "/devices/system/cpu/online", online)) {
    try {
      const auto cpus = parse_cpu_list(online);
      if (!cpus.empty()) return cpus.back();
    } catch (const std::invalid_argument&) {
    }
  }
  return std::max(0, static_cast<int>(std::thread::hardware_concurrency()) - 1);
}

Check check_preempt_rt(const HostPaths& p) {
  std::string rt, version;
  const bool flag = read_line(p.sys + "/kernel/realtime", rt) && rt == "1";
  read_line(p.proc + "/sys/kernel/version", version);
  if (version.empty()) {
    utsname u{};
    if (::uname(&u) == 0) version = u.version;
  }
  const bool in_version = version.find("PREEMPT_RT") != std::string::npos;
  if (flag || in_version)
    return make("kernel.preempt_rt", Verdict::pass, "PREEMPT_RT kernel (" + version + ")");
  return make("kernel.preempt_rt", Verdict::warn,
              "not a PREEMPT_RT kernel (" + version + "): wake-up latency tails of milliseconds under load",
              "install and boot a real-time kernel: apt-get install linux-image-rt-amd64");
}

Check check_rtprio(const ReadinessTarget& t) {
  rlimit r{};
  ::getrlimit(RLIMIT_RTPRIO, &r);
  const bool cap = has_capability(kCapSysNice);
  const std::string found = "RLIMIT_RTPRIO " + limit_text(r.rlim_cur) + (cap ? ", CAP_SYS_NICE" : "");
  if (t.priority <= 0) return make("rlimit.rtprio", Verdict::pass, found + " (no SCHED_FIFO asked for)");
  if (cap || r.rlim_cur == RLIM_INFINITY || r.rlim_cur >= static_cast<rlim_t>(t.priority))
    return make("rlimit.rtprio", Verdict::pass,
                found + ": SCHED_FIFO " + std::to_string(t.priority) + " allowed");
  return make("rlimit.rtprio", Verdict::fail,
              found + ": SCHED_FIFO " + std::to_string(t.priority) + " is not allowed",
              "/etc/security/limits.d/tasc.conf: '@tasc - rtprio 95' (log in again), or in the systemd "
              "unit: LimitRTPRIO=95");
}

Check check_memlock(const ReadinessTarget& t) {
  rlimit r{};
  ::getrlimit(RLIMIT_MEMLOCK, &r);
  const bool cap = has_capability(kCapIpcLock);
  const std::string found =
      "RLIMIT_MEMLOCK " + (r.rlim_cur == RLIM_INFINITY ? std::string("unlimited") : bytes_text(r.rlim_cur)) +
      (cap ? ", CAP_IPC_LOCK" : "");
  // mlockall(MCL_FUTURE) with a finite limit makes the process's later allocations fail at
  // the limit (rt_setup.hpp): only unlimited or the capability will do.
  if (cap || r.rlim_cur == RLIM_INFINITY)
    return make("rlimit.memlock", Verdict::pass, found + ": all memory can be locked");
  return make("rlimit.memlock", Verdict::fail,
              found + ": the loop cannot lock its memory (needs unlimited, at least " +
                  bytes_text(t.memlock_bytes) + " are in use)",
              "/etc/security/limits.d/tasc.conf: '@tasc - memlock unlimited' (log in again), or in the "
              "systemd unit: LimitMEMLOCK=infinity");
}

Check check_cap_sys_nice(const HostPaths& p) {
  const std::string status = read_all(p.proc + "/self/status");
  const auto at = status.find("CapEff:");
  if (at == std::string::npos)
    return make("cap.sys_nice", Verdict::warn, "cannot read CapEff from " + p.proc + "/self/status",
                "run on Linux with /proc mounted");
  unsigned long long eff = 0;
  std::istringstream(status.substr(at + 7)) >> std::hex >> eff;
  if (eff & (1ull << kCapSysNice))
    return make("cap.sys_nice", Verdict::pass, "CAP_SYS_NICE in the effective set");
  return make("cap.sys_nice", Verdict::warn,
              "no CAP_SYS_NICE: SCHED_FIFO only within RLIMIT_RTPRIO, no CPU affinity changes of other tasks",
              "setcap cap_sys_nice,cap_ipc_lock+ep $(command -v tasc), or AmbientCapabilities=CAP_SYS_NICE "
              "CAP_IPC_LOCK in the systemd unit");
}

Check check_isolated_cpus(const ReadinessTarget& t, const HostPaths& p) {
  std::string isolated_text, cmdline;
  read_line(p.sys + "/devices/system/cpu/isolated", isolated_text);
  read_line(p.proc + "/cmdline", cmdline);
  std::vector<int> isolated;
  try {
    isolated = parse_cpu_list(isolated_text);
  } catch (const std::invalid_argument& e) {
    return make("cpu.isolated", Verdict::warn, e.what(), "check " + p.sys + "/devices/system/cpu/isolated");
  }
  const int cpu = control_cpu(t, p);
  const std::string nohz = cmdline_value(cmdline, "nohz_full"), rcu = cmdline_value(cmdline, "rcu_nocbs");
  const std::string fix = "boot with isolcpus=" + std::to_string(cpu) + " nohz_full=" + std::to_string(cpu) +
                          " rcu_nocbs=" + std::to_string(cpu) +
                          " (GRUB_CMDLINE_LINUX in /etc/default/grub, update-grub) and run the loop on CPU " +
                          std::to_string(cpu);
  if (isolated.empty())
    return make(
        "cpu.isolated", Verdict::warn,
        "no isolated CPUs: the control CPU " + std::to_string(cpu) + " is shared with everything else", fix);
  const bool in = std::find(isolated.begin(), isolated.end(), cpu) != isolated.end();
  std::string found = "isolated CPUs " + join(isolated) + (nohz.empty() ? "" : ", nohz_full=" + nohz) +
                      (rcu.empty() ? "" : ", rcu_nocbs=" + rcu);
  if (!in)
    return make("cpu.isolated", Verdict::warn,
                found + "; the control CPU " + std::to_string(cpu) + " is not one of them",
                "run the loop on an isolated CPU (--cpu " + std::to_string(isolated.back()) + ")");
  if (nohz.empty() || rcu.empty())
    return make("cpu.isolated", Verdict::warn,
                found + "; without nohz_full / rcu_nocbs the tick still runs there", fix);
  return make("cpu.isolated", Verdict::pass,
              found + "; the control CPU " + std::to_string(cpu) + " is isolated");
}

Check check_governor(const ReadinessTarget& t, const HostPaths& p) {
  const int cpu = control_cpu(t, p);
  const std::string dir = p.sys + "/devices/system/cpu/cpu" + std::to_string(cpu) + "/cpufreq";
  std::string gov;
  if (!read_line(dir + "/scaling_governor", gov))
    return make("cpu.governor", Verdict::pass,
                "CPU " + std::to_string(cpu) + " has no cpufreq (fixed frequency, or set by a hypervisor)");
  if (gov == "performance")
    return make("cpu.governor", Verdict::pass, "CPU " + std::to_string(cpu) + " governor performance");
  return make(
      "cpu.governor", Verdict::warn,
      "CPU " + std::to_string(cpu) + " governor " + gov + ": the clock ramps with load, cycle times vary",
      "echo performance > " + dir + "/scaling_governor (or cpupower frequency-set -g performance)");
}

Check check_smt(const ReadinessTarget& t, const HostPaths& p) {
  const int cpu = control_cpu(t, p);
  std::string text;
  if (!read_line(p.sys + "/devices/system/cpu/cpu" + std::to_string(cpu) + "/topology/thread_siblings_list",
                 text))
    return make("cpu.smt", Verdict::pass, "CPU " + std::to_string(cpu) + ": no topology information");
  std::vector<int> sib;
  try {
    sib = parse_cpu_list(text);
  } catch (const std::invalid_argument& e) {
    return make("cpu.smt", Verdict::warn, e.what(), "check the CPU topology in sysfs");
  }
  sib.erase(std::remove(sib.begin(), sib.end(), cpu), sib.end());
  if (sib.empty())
    return make("cpu.smt", Verdict::pass, "CPU " + std::to_string(cpu) + " has its core to itself");
  return make("cpu.smt", Verdict::warn,
              "CPU " + std::to_string(cpu) + " shares its core with CPU " + join(sib) +
                  " (SMT): work there slows the loop",
              "disable SMT (boot with nosmt, or echo off > " + p.sys +
                  "/devices/system/cpu/smt/control), or isolate the siblings too");
}

LatencyResult measure_wakeup_latency(std::int64_t period_ns, double seconds, const ReadinessTarget& t) {
  LatencyResult r;
  r.period_ns = period_ns;
  const auto n = static_cast<std::uint64_t>(std::max(1.0, seconds * 1e9 / static_cast<double>(period_ns)));
  std::vector<std::int64_t> late(static_cast<std::size_t>(n));
  std::thread th([&] {
    const GrantItem fifo = set_fifo_priority(t.priority);
    const GrantItem cpu = set_cpu_affinity(t.cpu >= 0 ? t.cpu : kLastCpu);
    r.conditions =
        (fifo.granted ? "SCHED_FIFO " + std::to_string(t.priority) : "SCHED_OTHER (FIFO not granted)") +
        std::string(cpu.granted ? " on " + cpu.detail : ", no CPU affinity");
    std::int64_t next = monotonic_ns() + period_ns;
    for (std::uint64_t i = 0; i < n; ++i) {
      sleep_until_ns(next);
      late[static_cast<std::size_t>(i)] = monotonic_ns() - next;
      next += period_ns;
    }
  });
  th.join();
  r.samples = n;
  std::sort(late.begin(), late.end());
  const auto at = [&](double q) { return late[static_cast<std::size_t>(q * static_cast<double>(n - 1))]; };
  r.median_ns = at(0.5);
  r.p99_ns = at(0.99);
  r.max_ns = late.back();
  return r;
}

Check judge_latency(const LatencyResult& r) {
  char b[256];
  std::snprintf(b, sizeof b,
                "wake-up latency at %.3g ms over %llu periods (%s): median %.1f us, p99 %.1f us, max %.1f us",
                static_cast<double>(r.period_ns) * 1e-6, static_cast<unsigned long long>(r.samples),
                r.conditions.c_str(), static_cast<double>(r.median_ns) * 1e-3,
                static_cast<double>(r.p99_ns) * 1e-3, static_cast<double>(r.max_ns) * 1e-3);
  const double period = static_cast<double>(r.period_ns);
  if (static_cast<double>(r.p99_ns) <= 0.1 * period && static_cast<double>(r.max_ns) <= 0.5 * period)
    return make("latency", Verdict::pass, b);
  const std::string fix =
      "a PREEMPT_RT kernel, an isolated control CPU, SCHED_FIFO and memory lock (the checks above); then "
      "measure longer under load: cyclictest -m -p 80 -i " +
      std::to_string(r.period_ns / 1000) + " -a <cpu>";
  if (static_cast<double>(r.max_ns) < period)
    return make("latency", Verdict::warn,
                std::string(b) + ": within the period, but p99 > 10 % or max > 50 % of it", fix);
  return make("latency", Verdict::fail,
              std::string(b) + ": a wake-up came a whole period late (a missed cycle)", fix);
}

Check check_network_interface(const std::string& name, const std::string& id) {
  if (name.empty() || name.size() >= IFNAMSIZ)
    return make(id, Verdict::fail, "'" + name + "' is not an interface name", "name an interface (ip link)");
  const unsigned index = ::if_nametoindex(name.c_str());
  if (index == 0)
    return make(id, Verdict::fail, "no interface '" + name + "' (" + std::strerror(errno) + ")",
                "name an existing interface (ip link)");
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
  const bool ok = fd >= 0 && ::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  if (fd >= 0) ::close(fd);
  if (!ok)
    return make(id, Verdict::warn, "'" + name + "': cannot read its flags", "check ip link show " + name);
  const bool up = ifr.ifr_flags & IFF_UP, running = ifr.ifr_flags & IFF_RUNNING,
             multicast = ifr.ifr_flags & IFF_MULTICAST;
  if (!up || !running)
    return make(id, Verdict::fail, "'" + name + "' is " + (up ? "up but not running (no carrier)" : "down"),
                "ip link set " + name + " up (and check the cable)");
  if (!multicast)
    return make(id, Verdict::warn,
                "'" + name + "' is up, without multicast: DDS discovery needs peers configured",
                "ip link set " + name + " multicast on, or list the peers in the Cyclone DDS configuration");
  return make(id, Verdict::pass, "'" + name + "' is up, multicast");
}

}  // namespace tasc::realtime
