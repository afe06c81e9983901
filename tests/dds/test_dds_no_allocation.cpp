// With DDS on, the real-time cycle still does not touch the heap: the RoSta closed loop runs
// in the periodic runner with a DdsBridge (state published, commands read) while another
// participant in this process sends real commands over loopback every 20 ms; the cycle
// pops and applies them at its boundary. The heap-allocation counter of tests/support is
// active on the cycle thread around every cycle after a warm-up.
#include <gtest/gtest.h>
#include <unistd.h>
#include <tasc/dds/bridge.hpp>
#include <tasc/dds/endpoint.hpp>
#include <tasc/runtime/closed_loop.hpp>

#include <rosta/rosta.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <new>
#include <thread>

#include "support/allocation_counter.hpp"
#include "tasc_msgs.h"

namespace {

using tasc::test::AllocationGuard;
using Rosta = tasc::tasks::rosta::Task;

constexpr std::uint64_t kWarmup = 200;
std::atomic<long> g_allocations{0}, g_deallocations{0};
std::atomic<std::uint64_t> g_counted_cycles{0};
alignas(AllocationGuard) thread_local unsigned char t_guard[sizeof(AllocationGuard)];
thread_local bool t_active = false;

struct CountingHooks {
  static void begin(std::uint64_t cycle) noexcept {
    if (cycle < kWarmup) return;
    new (t_guard) AllocationGuard;
    t_active = true;
  }
  static void end(std::uint64_t) noexcept {
    if (!t_active) return;
    auto* g = std::launder(reinterpret_cast<AllocationGuard*>(t_guard));
    const auto c = g->counts();
    g_allocations += c.allocations;
    g_deallocations += c.deallocations;
    ++g_counted_cycles;
    g->~AllocationGuard();
    t_active = false;
  }
};

TEST(DdsNoAllocation, CyclesWithTelemetryAndCommandsDoNotTouchTheHeap) {
  tasc::dds::BridgeSettings bs;
  const char* d = std::getenv("TASC_TEST_DDS_DOMAIN");
  bs.network.domain_id = d ? std::atoi(d) : 151;
  bs.network.ns = "alloc" + std::to_string(getpid()) + "/tasc";
  bs.commands = true;
  tasc::dds::DdsBridge bridge(bs);

  tasc::runtime::RunSettings s;
  s.realtime = true;
  s.rate = 2000;
  s.seconds = 6.5;
  s.rt.warn = false;
  s.telemetry = &bridge;

  std::atomic<bool> done{false};
  std::atomic<int> sent{0};
  std::thread sender([&] {
    tasc::dds::Participant p(bs.network);
    tasc::dds::Writer<tasc_msgs_msg_dds__Command_> w(p, tasc_msgs_msg_dds__Command__desc,
                                                     tasc::dds::topic_name(bs.network, "command"),
                                                     tasc::dds::TopicQos::command);
    while (!done && w.matched() < 1) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    for (std::uint64_t id = 1; !done; ++id) {
      tasc_msgs_msg_dds__NamedValue_ ref{const_cast<char*>("a.force_z"), id % 2 ? -9.5 : -10.0};
      tasc_msgs_msg_dds__NamedValue_ weight{const_cast<char*>("b.u"), id % 2 ? 0.5 : 1.0};
      tasc_msgs_msg_dds__Command_ c{};
      c.client = const_cast<char*>("alloc-test");
      c.id = id;
      c.references = {1, 1, &ref, false};
      c.weights = {1, 1, &weight, false};
      w.write(c);
      ++sent;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  tasc::runtime::ClosedLoop<Rosta> loop(s);
  const auto r = loop.run_realtime<CountingHooks>();
  done = true;
  sender.join();

  const auto st = bridge.stats();
  std::printf("[ info ] %llu cycles counted, %d commands sent, %llu accepted, %llu states published\n",
              static_cast<unsigned long long>(g_counted_cycles.load()), sent.load(),
              static_cast<unsigned long long>(st.commands_accepted),
              static_cast<unsigned long long>(st.states_published));
  ASSERT_GE(g_counted_cycles.load(), 10'000u) << "too few cycles ran to make the claim (machine too loaded?)";
  EXPECT_GE(st.commands_accepted, 50u) << "commands did not reach the cycle";
  EXPECT_LE(st.commands_rejected, 2u) << "only those that came after the last cycle may be rejected";
  EXPECT_GT(st.states_published, 10'000u);
  EXPECT_EQ(bridge.error(), "");
  EXPECT_EQ(g_allocations.load(), 0) << "the real-time cycle allocated";
  EXPECT_EQ(g_deallocations.load(), 0) << "the real-time cycle freed memory";
  EXPECT_EQ(r.realtime.report.faults, 0u);
}

}  // namespace
