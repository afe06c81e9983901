// Real-time readiness of a host (`tasc doctor`): what a robot controller PC needs for a
// fixed-rate loop, checked from /proc and /sys and measured, each with a verdict and the
// fix. Read-only: nothing here changes the system. Linux only; no hardware.
//
// Every check reads its files under a HostPaths root, so the tests can give each verdict
// a tree of real files of their own; the doctor uses "/proc" and "/sys".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tasc::realtime {

enum class Verdict : std::uint8_t { pass, warn, fail };
const char* to_string(Verdict v);

/// One line of the doctor's table.
struct Check {
  std::string id;  // "kernel.preempt_rt", "cpu.isolated", ...
  Verdict verdict = Verdict::pass;
  std::string summary;  // what was found, one line
  std::string fix;      // what to do about a warn or fail (empty for pass)
};

/// The worst verdict of `checks` (pass if empty).
Verdict worst(const std::vector<Check>& checks);

struct HostPaths {
  std::string proc = "/proc";
  std::string sys = "/sys";
};

/// What the loop will ask for (from the configuration or the doctor's options).
struct ReadinessTarget {
  int priority = 80;                                       // SCHED_FIFO priority of the cycle thread
  int cpu = -1;                                            // the control CPU; -1: the last online CPU
  std::uint64_t memlock_bytes = std::uint64_t{256} << 20;  // what the process locks, at least
};

/// PREEMPT_RT: /sys/kernel/realtime is 1, or the kernel's version string says PREEMPT_RT.
Check check_preempt_rt(const HostPaths& p = {});
/// RLIMIT_RTPRIO (or CAP_SYS_NICE) allows the priority.
Check check_rtprio(const ReadinessTarget& t);
/// RLIMIT_MEMLOCK (or CAP_IPC_LOCK) allows locking all memory.
Check check_memlock(const ReadinessTarget& t);
/// CAP_SYS_NICE in the effective set (/proc/self/status CapEff).
Check check_cap_sys_nice(const HostPaths& p = {});
/// isolcpus / nohz_full / rcu_nocbs (/sys/devices/system/cpu/isolated, /proc/cmdline) and
/// whether the control CPU is among them.
Check check_isolated_cpus(const ReadinessTarget& t, const HostPaths& p = {});
/// The control CPU's frequency governor (performance, or no cpufreq).
Check check_governor(const ReadinessTarget& t, const HostPaths& p = {});
/// Other online hardware threads on the control CPU's core.
Check check_smt(const ReadinessTarget& t, const HostPaths& p = {});

/// The control CPU: t.cpu, or the last online CPU (/sys/devices/system/cpu/online).
int control_cpu(const ReadinessTarget& t, const HostPaths& p = {});
/// A CPU list as the kernel writes it ("0-3,8,10-11") -> the CPUs; empty text -> none.
/// Throws std::invalid_argument naming the text if it is not a CPU list.
std::vector<int> parse_cpu_list(const std::string& text);

/// The wake-up latency of a periodic thread (clock_nanosleep TIMER_ABSTIME at `period_ns`,
/// SCHED_FIFO at the target's priority and on its CPU when granted) over `seconds`.
struct LatencyResult {
  std::int64_t period_ns = 0;
  std::uint64_t samples = 0;
  std::int64_t median_ns = 0, p99_ns = 0, max_ns = 0;
  std::string conditions;  // "SCHED_FIFO 80 on CPU 1" or what was not granted
};
LatencyResult measure_wakeup_latency(std::int64_t period_ns, double seconds, const ReadinessTarget& t);
/// pass: p99 <= 10 % and max <= 50 % of the period; warn: max < one period; fail: a wake-up
/// a whole period late (the loop would miss a period).
Check judge_latency(const LatencyResult& r);

/// A network interface for DDS: exists, up, and (for discovery) multicast.
Check check_network_interface(const std::string& name, const std::string& id);

}  // namespace tasc::realtime
