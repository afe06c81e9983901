// Commands over DDS into the RoSta closed loop (real loop, real Cyclone on loopback):
//  * a burst of 200 commands written back to back gets exactly 200 replies — applied, or
//    rejected as "queue full" — none lost;
//  * a tunable parameter outside a finite range is rejected even where the task file gives
//    no bound (cart.wheel_radius = 1e300 used to be accepted and faulted the loop for the rest
//    of the run), and one that would make the next cycle fault is rejected by the task's
//    model (ParameterModelCheck) before it reaches the loop.
// Every count asserted is one the test controls: the runs end by a command (mode stop) the
// test sends when it is done, not by a time limit.
#include <gtest/gtest.h>
#include <unistd.h>
#include <tasc/dds/bridge.hpp>
#include <tasc/dds/endpoint.hpp>
#include <tasc/loop/closed_loop.hpp>

#include <rosta/rosta.hpp>

#include <chrono>
#include <cmath>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "dds_test_network.hpp"
#include "tasc_msgs.h"

namespace {

using namespace tasc;
using Rosta = tasks::rosta::Task;

dds::NetworkSettings network(const std::string& tag) {
  return test::dds_test_network(tag, 152);
}

struct Reply {
  bool accepted = false;
  std::string reason;
  std::uint64_t cycle = 0;
};

/// A client on its own participant: writes commands, collects every reply by id.
class Client {
 public:
  explicit Client(const dds::NetworkSettings& net)
      : p_(net),
        replies_(p_, tasc_msgs_msg_dds__CommandReply__desc, dds::topic_name(net, "command_reply"),
                 dds::TopicQos::command),
        commands_(p_, tasc_msgs_msg_dds__Command__desc, dds::topic_name(net, "command"),
                  dds::TopicQos::command) {}

  bool wait_matched(double seconds) {
    for (int i = 0; i < seconds * 100; ++i) {
      if (commands_.matched() >= 1 && replies_.matched() >= 1) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  void send(std::uint64_t id, const std::vector<std::pair<std::string, double>>& references,
            const std::vector<std::pair<std::string, double>>& parameters = {}, std::uint8_t mode = 0) {
    std::vector<tasc_msgs_msg_dds__NamedValue_> r, p;
    for (const auto& [n, v] : references) r.push_back({const_cast<char*>(n.c_str()), v});
    for (const auto& [n, v] : parameters) p.push_back({const_cast<char*>(n.c_str()), v});
    tasc_msgs_msg_dds__Command_ c{};
    c.client = const_cast<char*>("commands-test");
    c.id = id;
    c.mode = mode;
    c.references = {static_cast<std::uint32_t>(r.size()), static_cast<std::uint32_t>(r.size()), r.data(),
                    false};
    c.parameters = {static_cast<std::uint32_t>(p.size()), static_cast<std::uint32_t>(p.size()), p.data(),
                    false};
    commands_.write(c);
  }

  /// Takes replies until `done()` or `seconds` pass (a generous bound, not a sleep: it
  /// returns as soon as they are there).
  template <class Done>
  void collect(Done&& done, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!done() && std::chrono::steady_clock::now() < until) {
      replies_.take([&](const tasc_msgs_msg_dds__CommandReply_& r) {
        if (std::string(r.client ? r.client : "") != "commands-test") return;
        ++count[r.id];
        got[r.id] = Reply{r.accepted, r.reason ? r.reason : "", r.applied_cycle};
      });
      if (!done()) replies_.wait(DDS_MSECS(20));
    }
  }
  Reply request(std::uint64_t id, const std::vector<std::pair<std::string, double>>& references,
                const std::vector<std::pair<std::string, double>>& parameters = {}, std::uint8_t mode = 0) {
    send(id, references, parameters, mode);
    collect([&] { return got.count(id) > 0; }, 30);
    return got.count(id) ? got[id] : Reply{false, "no reply within 30 s", 0};
  }

  std::map<std::uint64_t, Reply> got;
  std::map<std::uint64_t, int> count;

 private:
  dds::Participant p_;
  dds::Reader<tasc_msgs_msg_dds__CommandReply_> replies_;
  dds::Writer<tasc_msgs_msg_dds__Command_> commands_;
};

/// The RoSta loop in real time at 1 kHz with the bridge, on a thread; at most 60 s (the
/// tests end it earlier with mode stop).
struct Loop {
  explicit Loop(dds::DdsBridge& bridge) {
    s.realtime = true;
    s.rate = 1000;
    s.seconds = 60;
    s.rt.warn = false;
    s.telemetry = &bridge;
    thread = std::thread([this] {
      try {
        loop::ClosedLoop<Rosta> loop(s);
        result = loop.run();
      } catch (const std::exception& e) {
        error = e.what();
      }
    });
  }
  void join() { thread.join(); }
  loop::RunSettings s;
  loop::RunResult result;
  std::string error;
  std::thread thread;
};

/// A bridge with commands on, a client, and the loop running with them.
struct Rig {
  static dds::BridgeSettings settings(const dds::NetworkSettings& net) {
    dds::BridgeSettings bs;
    bs.network = net;
    bs.commands = true;
    return bs;
  }
  explicit Rig(const std::string& tag)
      : net(network(tag)), bridge(settings(net)), client(net), loop(bridge) {}
  dds::NetworkSettings net;
  dds::DdsBridge bridge;
  Client client;
  Loop loop;
};

TEST(DdsCommands, EveryCommandOfABurstGetsExactlyOneReply) {
  Rig rig("burst");
  auto& [net, bridge, client, loop] = rig;
  ASSERT_TRUE(client.wait_matched(30)) << "no discovery on loopback";
  // The loop runs once the first command is applied.
  ASSERT_TRUE(client.request(1, {{"a.force_z", -10}}).accepted);

  constexpr std::uint64_t kBurst = 200;
  for (std::uint64_t id = 100; id < 100 + kBurst; ++id)
    client.send(id, {{"a.force_z", id % 2 ? -9.9 : -10.0}});
  client.collect([&] { return client.got.size() >= 1 + kBurst; }, 60);
  int accepted = 0, queue_full = 0;
  for (std::uint64_t id = 100; id < 100 + kBurst; ++id) {
    ASSERT_EQ(client.count[id], 1) << "command " << id << ": " << client.count[id] << " replies";
    const Reply& r = client.got[id];
    if (r.accepted) {
      ++accepted;
      EXPECT_GT(r.cycle, 0u);
    } else {
      EXPECT_EQ(r.reason.rfind("queue full: ", 0), 0u) << "command " << id << ": " << r.reason;
      ++queue_full;
    }
  }
  std::printf("[ info ] burst of %llu: %d applied, %d rejected as queue full\n",
              static_cast<unsigned long long>(kBurst), accepted, queue_full);
  EXPECT_GE(accepted, 16) << "at least the queue's depth is applied";
  EXPECT_EQ(accepted + queue_full, static_cast<int>(kBurst));

  ASSERT_TRUE(client.request(1000, {}, {}, 3).accepted) << "mode stop";
  loop.join();
  ASSERT_EQ(loop.error, "");
  EXPECT_EQ(loop.result.faults, 0u);
  const auto st = bridge.stats();
  EXPECT_EQ(st.commands_accepted + st.commands_rejected, 1 + kBurst + 1) << "the bridge replied to each";
  EXPECT_EQ(st.commands_rejected, static_cast<std::uint64_t>(queue_full));
  EXPECT_EQ(bridge.error(), "");
}

TEST(DdsCommands, AParameterOutsideAFiniteRangeNeverReachesTheLoop) {
  Rig rig("param");
  auto& [net, bridge, client, loop] = rig;
  ASSERT_TRUE(client.wait_matched(30)) << "no discovery on loopback";
  // The loop runs once a first command is applied (before the kernel has started, a
  // parameter cannot be judged by the model: "the loop has not started yet").
  ASSERT_TRUE(client.request(9, {{"a.force_z", -10}}).accepted);
  // The range of cart.wheel_radius is the task file's (a template without one would get the
  // fallback span around its default, dds::parameter_range).
  dds::ParameterRange range;
  for (const auto& p : Rosta::info().parameters)
    if (std::string(p.name) == "cart.wheel_radius") range = dds::parameter_range(p.min, p.max, p.value);
  ASSERT_TRUE(std::isfinite(range.max) && range.max < 1e299);
  Reply r = client.request(1, {}, {{"cart.wheel_radius", 1e300}});
  EXPECT_FALSE(r.accepted);
  // The range the task file declares (diff_drive_cart.yaml: 0.01 .. 1 m).
  EXPECT_EQ(r.reason.rfind("out of limits: parameter 'cart.wheel_radius' = 1e+300 is outside 0.01 .. 1", 0),
            0u)
      << r.reason;
  r = client.request(2, {}, {{"cart.wheel_radius", range.max * 1.01}});
  EXPECT_FALSE(r.accepted) << "above the max";
  EXPECT_EQ(r.reason.rfind("out of limits: ", 0), 0u) << r.reason;
  r = client.request(3, {}, {{"cart.wheel_radius", 0.1}});
  EXPECT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(client.request(4, {}, {}, 3).accepted) << "mode stop";
  loop.join();
  ASSERT_EQ(loop.error, "");
  EXPECT_EQ(loop.result.faults, 0u) << "a parameter command faulted the loop";
}

// The task's model, asked directly: the start state of RoSta.
std::unique_ptr<loop::ParameterModelCheck<Rosta>> rosta_check(std::vector<double>& values,
                                                              std::vector<std::string>& names) {
  using Kernel = TaskKernel<Rosta>;
  const auto& info = Rosta::info();
  Rosta::VectorQ q;
  for (int i = 0; i < Rosta::nq; ++i) q[i] = info.robot[static_cast<size_t>(i)].nominal;
  const Rosta::VectorP P = Rosta::default_parameters();
  const Rosta::VectorU u = Kernel::nominal_uncertainty();
  Rosta::VectorF f = Rosta::VectorF::Zero();
  Rosta::features_direct(P, q, u, f);
  EXPECT_TRUE(FeatureResolver<Rosta>().resolve(P, q, u, f).converged);
  std::vector<int> index;
  for (const auto& p : info.parameters)
    if (p.tunable) {
      index.push_back(p.index);
      values.push_back(p.value);
      names.emplace_back(p.name);
    }
  auto check =
      std::make_unique<loop::ParameterModelCheck<Rosta>>(Kernel::Settings{}, std::vector<int>{}, index);
  check->set_start(q, f, u);
  return check;
}

TEST(DdsCommands, TheTaskModelRejectsParametersThatWouldFaultTheNextCycle) {
  std::vector<double> values;
  std::vector<std::string> names;
  {
    // Before the kernel has started (the telemetry starts first) nothing can be judged.
    loop::ParameterModelCheck<Rosta> early(TaskKernel<Rosta>::Settings{}, {}, {});
    EXPECT_EQ(early.check({}, nullptr), "the loop has not started yet");
  }
  auto check = rosta_check(values, names);
  EXPECT_EQ(check->check(values, nullptr), "") << "the default parameters run";
  const auto at = [&](const std::string& name) {
    for (size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return k;
    ADD_FAILURE() << "no tunable parameter " << name;
    return size_t{0};
  };
  auto v = values;
  v[at("cart.wheel_radius")] = 1e300;  // what faulted the loop: A S overflows in the solve
  EXPECT_EQ(check->check(v, nullptr), "the actuator command is not finite");
  v = values;
  v[at("cart.track")] = 0;  // eq. (15) divides by the track
  EXPECT_NE(check->check(v, nullptr), "");
  v = values;
  v[at("cart.wheel_radius")] = NAN;
  EXPECT_NE(check->check(v, nullptr), "");
  EXPECT_NE(check->check({1.0}, nullptr).find("parameter values"), std::string::npos) << "wrong size";
}

TEST(DdsCommands, TheBridgeAsksTheModelBeforeTheLoop) {
  // A layout whose task file would allow up to 1e298 (finite): the range passes, the model
  // does not; the rejection names the parameter, its value and why.
  std::vector<double> values;
  std::vector<std::string> names;
  auto check = rosta_check(values, names);
  loop::LoopLayout l;
  l.task = "rosta";
  l.rate = 1000;
  l.outputs = {"a.force_z"};
  l.units = {"N"};
  l.tolerances = {0.2};
  l.targets = {-10};
  l.target_rates = {INFINITY};
  l.gains = {2};
  l.weights = {1};
  l.robot = {"q"};
  l.actuators = {"cmd.0"};
  size_t k = 0;
  for (const auto& p : Rosta::info().parameters)
    if (p.tunable) {
      l.parameters.push_back(names[k]);
      l.parameter_index.push_back(p.index);
      l.parameter_values.push_back(values[k]);
      l.parameter_default.push_back(values[k]);
      l.parameter_min.push_back(-1e298);
      l.parameter_max.push_back(1e298);
      ++k;
    }
  l.model_check = std::move(check);

  const auto net = network("model");
  dds::BridgeSettings bs;
  bs.network = net;
  bs.commands = true;
  dds::DdsBridge bridge(bs);
  Client client(net);
  bridge.begin(l);
  ASSERT_TRUE(client.wait_matched(30)) << "no discovery on loopback";
  const Reply r = client.request(1, {}, {{"cart.wheel_radius", 1e297}});
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason,
            "would fault: parameter 'cart.wheel_radius' = 1e+297: the actuator command is not finite");
  bridge.end({});
  EXPECT_EQ(bridge.stats().commands_rejected, 1u);
}

}  // namespace
