// tasc doctor's checks (kernel/include/tasc/realtime/readiness.hpp): each verdict from a
// tree of real files shaped like /proc and /sys, written by the test.
#include <tasc/realtime/readiness.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace tasc::realtime {
namespace {

namespace fs = std::filesystem;

class FakeHost : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("tasc-readiness-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    paths_.proc = (root_ / "proc").string();
    paths_.sys = (root_ / "sys").string();
    write("proc/sys/kernel/version", "#1 SMP PREEMPT_DYNAMIC Debian 6.1.0-58");
    write("proc/cmdline", "BOOT_IMAGE=/vmlinuz root=/dev/sda1 quiet");
    write("sys/devices/system/cpu/online", "0-3");
    write("sys/devices/system/cpu/isolated", "");
  }
  void TearDown() override { fs::remove_all(root_); }
  void write(const std::string& rel, const std::string& text) {
    const fs::path p = root_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text << "\n";
  }
  fs::path root_;
  HostPaths paths_;
};

TEST_F(FakeHost, PreemptRtFromTheFlagOrTheVersion) {
  EXPECT_EQ(check_preempt_rt(paths_).verdict, Verdict::warn);
  EXPECT_NE(check_preempt_rt(paths_).fix.find("linux-image-rt-amd64"), std::string::npos);
  write("sys/kernel/realtime", "1");
  EXPECT_EQ(check_preempt_rt(paths_).verdict, Verdict::pass);
  fs::remove(root_ / "sys/kernel/realtime");
  write("proc/sys/kernel/version", "#1 SMP PREEMPT_RT Debian 6.1.0-58-rt");
  EXPECT_EQ(check_preempt_rt(paths_).verdict, Verdict::pass);
  EXPECT_TRUE(check_preempt_rt(paths_).fix.empty());
}

TEST_F(FakeHost, TheControlCpuIsTheLastOnlineOneUnlessGiven) {
  EXPECT_EQ(control_cpu({}, paths_), 3);
  write("sys/devices/system/cpu/online", "0-1,4-5");
  EXPECT_EQ(control_cpu({}, paths_), 5);
  ReadinessTarget t;
  t.cpu = 2;
  EXPECT_EQ(control_cpu(t, paths_), 2);
}

TEST_F(FakeHost, IsolatedCpus) {
  ReadinessTarget t;
  Check c = check_isolated_cpus(t, paths_);
  EXPECT_EQ(c.verdict, Verdict::warn);
  EXPECT_NE(c.summary.find("no isolated CPUs"), std::string::npos) << c.summary;
  EXPECT_NE(c.fix.find("isolcpus=3 nohz_full=3 rcu_nocbs=3"), std::string::npos) << c.fix;

  write("sys/devices/system/cpu/isolated", "2");
  c = check_isolated_cpus(t, paths_);  // CPU 3 is not isolated
  EXPECT_EQ(c.verdict, Verdict::warn);
  EXPECT_NE(c.fix.find("--cpu 2"), std::string::npos) << c.fix;

  write("sys/devices/system/cpu/isolated", "2-3");
  c = check_isolated_cpus(t, paths_);  // isolated, but the tick still runs there
  EXPECT_EQ(c.verdict, Verdict::warn);
  EXPECT_NE(c.summary.find("nohz_full"), std::string::npos) << c.summary;

  write("proc/cmdline", "root=/dev/sda1 isolcpus=2-3 nohz_full=2-3 rcu_nocbs=2-3");
  c = check_isolated_cpus(t, paths_);
  EXPECT_EQ(c.verdict, Verdict::pass) << c.summary;

  write("sys/devices/system/cpu/isolated", "garbage");
  EXPECT_EQ(check_isolated_cpus(t, paths_).verdict, Verdict::warn);
}

TEST_F(FakeHost, Governor) {
  ReadinessTarget t;
  EXPECT_EQ(check_governor(t, paths_).verdict, Verdict::pass);  // no cpufreq (a VM)
  write("sys/devices/system/cpu/cpu3/cpufreq/scaling_governor", "powersave");
  Check c = check_governor(t, paths_);
  EXPECT_EQ(c.verdict, Verdict::warn);
  EXPECT_NE(c.fix.find("cpu3/cpufreq/scaling_governor"), std::string::npos) << c.fix;
  write("sys/devices/system/cpu/cpu3/cpufreq/scaling_governor", "performance");
  EXPECT_EQ(check_governor(t, paths_).verdict, Verdict::pass);
}

TEST_F(FakeHost, SmtSiblings) {
  ReadinessTarget t;
  write("sys/devices/system/cpu/cpu3/topology/thread_siblings_list", "3");
  EXPECT_EQ(check_smt(t, paths_).verdict, Verdict::pass);
  write("sys/devices/system/cpu/cpu3/topology/thread_siblings_list", "1,3");
  const Check c = check_smt(t, paths_);
  EXPECT_EQ(c.verdict, Verdict::warn);
  EXPECT_NE(c.summary.find("shares its core with CPU 1"), std::string::npos) << c.summary;
}

TEST_F(FakeHost, CapSysNiceFromCapEff) {
  write("proc/self/status", "Name:\ttasc\nCapEff:\t0000000000000000\n");
  EXPECT_EQ(check_cap_sys_nice(paths_).verdict, Verdict::warn);
  write("proc/self/status", "Name:\ttasc\nCapEff:\t0000000000800000\n");  // bit 23
  EXPECT_EQ(check_cap_sys_nice(paths_).verdict, Verdict::pass);
}

TEST(Readiness, CpuLists) {
  EXPECT_EQ(parse_cpu_list("0-3,8,10-11\n"), (std::vector<int>{0, 1, 2, 3, 8, 10, 11}));
  EXPECT_TRUE(parse_cpu_list("").empty());
  for (const char* bad : {"a", "3-1", "1,,2", "-1", "1-", "99999999", "0-99999999"})
    EXPECT_THROW(parse_cpu_list(bad), std::invalid_argument) << bad;
}

TEST(Readiness, LatencyVerdicts) {
  LatencyResult r;
  r.period_ns = 1'000'000;
  r.samples = 1000;
  r.median_ns = 20'000, r.p99_ns = 80'000, r.max_ns = 400'000;
  EXPECT_EQ(judge_latency(r).verdict, Verdict::pass);
  r.p99_ns = 150'000;  // p99 above 10 %
  EXPECT_EQ(judge_latency(r).verdict, Verdict::warn);
  r.p99_ns = 80'000, r.max_ns = 600'000;  // max above 50 %
  EXPECT_EQ(judge_latency(r).verdict, Verdict::warn);
  r.max_ns = 1'000'000;  // a whole period late
  const Check c = judge_latency(r);
  EXPECT_EQ(c.verdict, Verdict::fail);
  EXPECT_NE(c.fix.find("cyclictest"), std::string::npos);
}

TEST(Readiness, TheLatencyMeasurementCountsItsPeriods) {
  const LatencyResult r = measure_wakeup_latency(1'000'000, 0.05, ReadinessTarget{.priority = 0});
  EXPECT_EQ(r.samples, 50u);
  EXPECT_GE(r.median_ns, 0);
  EXPECT_LE(r.median_ns, r.p99_ns);
  EXPECT_LE(r.p99_ns, r.max_ns);
  EXPECT_NE(r.conditions.find("SCHED_OTHER"), std::string::npos) << r.conditions;
}

TEST(Readiness, WorstVerdict) {
  EXPECT_EQ(worst({}), Verdict::pass);
  EXPECT_EQ(worst({Check{"a", Verdict::pass, "", ""}, Check{"b", Verdict::warn, "", ""}}), Verdict::warn);
  EXPECT_EQ(worst({Check{"a", Verdict::fail, "", ""}, Check{"b", Verdict::warn, "", ""}}), Verdict::fail);
}

TEST(Readiness, NetworkInterfaces) {
  EXPECT_EQ(check_network_interface("tascnosuch0", "dds.interface").verdict, Verdict::fail);
  EXPECT_EQ(check_network_interface("", "dds.interface").verdict, Verdict::fail);
  EXPECT_EQ(check_network_interface(std::string(40, 'x'), "dds.interface").verdict, Verdict::fail);
  const Check lo = check_network_interface("lo", "dds.interface");  // lo is up, without multicast
  EXPECT_NE(lo.verdict, Verdict::fail) << lo.summary;
}

}  // namespace
}  // namespace tasc::realtime
