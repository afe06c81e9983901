// With DDS on, the real-time cycle still does not touch the heap: the RoSta closed loop runs
// in the periodic runner with a DdsBridge (state published, commands read) while another
// participant in this process sends real commands over loopback every 20 ms, each after the
// reply to the previous one, and ends the run with mode stop once enough cycles were counted;
// the cycle pops and applies them at its boundary. The heap-allocation counter of tests/support is
// active on the cycle thread around every cycle after a warm-up.
#include <gtest/gtest.h>
#include <unistd.h>
#include <tasc/dds/bridge.hpp>
#include <tasc/dds/endpoint.hpp>
#include <tasc/loop/closed_loop.hpp>

#include <rosta/rosta.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <new>
#include <thread>

#include <tasc/realtime/allocation_counter.hpp>

#include "dds_test_network.hpp"
#include "tasc_msgs.h"

namespace {

using tasc::realtime::AllocationGuard;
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
  bs.network = tasc::test::dds_test_network("alloc", 151);
  bs.commands = true;
  tasc::dds::DdsBridge bridge(bs);

  tasc::loop::RunSettings s;
  s.realtime = true;
  s.rate = 2000;
  s.seconds = 60;  // an upper bound: the sender ends the run with mode stop when it is done
  s.rt.warn = false;
  s.telemetry = &bridge;

  // The sender: one command every 20 ms, each after the reply to the one before, until the
  // counter has seen enough cycles and at least kCommands were applied; then mode stop. What
  // the test asserts is what it sent, not what the scheduler let through in a given time.
  constexpr int kCommands = 100;
  constexpr std::uint64_t kCycles = 10'000;
  std::atomic<int> sent{0}, accepted{0}, rejected{0};
  std::atomic<bool> stopped{false};
  std::string first_rejection;
  std::thread sender([&] {
    tasc::dds::Participant p(bs.network);
    tasc::dds::Reader<tasc_msgs_msg_dds__CommandReply_> replies(
        p, tasc_msgs_msg_dds__CommandReply__desc, tasc::dds::topic_name(bs.network, "command_reply"),
        tasc::dds::TopicQos::command);
    tasc::dds::Writer<tasc_msgs_msg_dds__Command_> w(p, tasc_msgs_msg_dds__Command__desc,
                                                     tasc::dds::topic_name(bs.network, "command"),
                                                     tasc::dds::TopicQos::command);
    for (int i = 0; i < 3000 && (w.matched() < 1 || replies.matched() < 1); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    for (std::uint64_t id = 1;; ++id) {
      const bool last = accepted >= kCommands && g_counted_cycles >= kCycles + kWarmup;
      tasc_msgs_msg_dds__NamedValue_ ref{const_cast<char*>("a.force_z"), id % 2 ? -9.5 : -10.0};
      tasc_msgs_msg_dds__NamedValue_ weight{const_cast<char*>("b.u"), id % 2 ? 0.5 : 1.0};
      tasc_msgs_msg_dds__Command_ c{};
      c.client = const_cast<char*>("alloc-test");
      c.id = id;
      if (last) {
        c.mode = 3;  // stop
      } else {
        c.references = {1, 1, &ref, false};
        c.weights = {1, 1, &weight, false};
      }
      w.write(c);
      ++sent;
      bool replied = false;
      for (int i = 0; i < 1500 && !replied; ++i) {  // 30 s for one reply: generous
        replies.take([&](const tasc_msgs_msg_dds__CommandReply_& r) {
          if (r.id != id) return;
          replied = true;
          if (r.accepted) {
            ++accepted;
          } else {
            if (rejected++ == 0) first_rejection = r.reason ? r.reason : "";
          }
        });
        if (!replied) replies.wait(DDS_MSECS(20));
      }
      if (!replied || rejected > 0) return;  // the assertions below say what went wrong
      if (last) {
        stopped = true;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  tasc::loop::ClosedLoop<Rosta> loop(s);
  const auto r = loop.run_realtime<CountingHooks>();
  sender.join();

  const auto st = bridge.stats();
  std::printf("[ info ] %llu cycles counted, %d commands sent, %llu accepted, %llu states published\n",
              static_cast<unsigned long long>(g_counted_cycles.load()), sent.load(),
              static_cast<unsigned long long>(st.commands_accepted),
              static_cast<unsigned long long>(st.states_published));
  ASSERT_TRUE(stopped) << "the sender did not finish: " << sent << " sent, " << accepted << " accepted, "
                       << rejected << " rejected (first: '" << first_rejection << "')";
  EXPECT_GE(g_counted_cycles.load(), kCycles);
  EXPECT_EQ(rejected.load(), 0) << first_rejection;
  EXPECT_EQ(accepted.load(), sent.load())
      << "every command the test sent was applied, the last one (stop) too";
  EXPECT_EQ(st.commands_accepted, static_cast<std::uint64_t>(sent.load()));
  EXPECT_EQ(st.commands_rejected, 0u);
  EXPECT_LT(r.realtime.report.cycles, static_cast<std::uint64_t>(60 * 2000))
      << "the stop command ended the run";
  EXPECT_EQ(st.states_published + st.states_timed_out + st.states_dropped, r.realtime.report.ring_pushed)
      << "every record of the logging thread was published or counted as timed out or dropped";
  EXPECT_EQ(bridge.error(), "");
  EXPECT_EQ(g_allocations.load(), 0) << "the real-time cycle allocated";
  EXPECT_EQ(g_deallocations.load(), 0) << "the real-time cycle freed memory";
  EXPECT_EQ(r.realtime.report.faults, 0u);
}

}  // namespace
