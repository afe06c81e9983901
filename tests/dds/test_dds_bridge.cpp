// The DDS bridge in one process with a real subscriber on its own participant (Cyclone on
// loopback): every state arrives in order with its contents, the JointState view has the
// ROS 2 layout, and the publisher does not leak over 1e5 samples. Plus the command validator.
#include <gtest/gtest.h>
#include <tasc/dds/bridge.hpp>
#include <tasc/dds/endpoint.hpp>

#include <unistd.h>

#include <arpa/inet.h>
#include <netinet/in.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds_test_network.hpp"
#include "tasc_msgs.h"

namespace {

using namespace tasc;

dds::NetworkSettings network() {
  return test::dds_test_network("gtest", 150);
}

loop::LoopLayout layout() {
  loop::LoopLayout l;
  l.task = "demo";
  l.rate = 1000;
  l.outputs = {"a.force_z", "b.u"};
  l.units = {"N", ""};
  l.tolerances = {0.2, 0.001};
  l.robot = {"arm.q1", "arm.q2", "cart.x_r"};
  l.features = {"f0", "f1", "f2", "f3", "f4", "f5"};
  l.actuators = {"cmd.0", "cmd.1"};
  l.targets = {-10, 0};
  l.target_rates = {INFINITY, INFINITY};
  l.gains = {2, 2};
  l.weights = {1, 1};
  l.parameters = {"a.kz"};
  l.parameter_index = {3};
  l.parameter_values = {1000};
  l.parameter_min = {0};
  l.parameter_max = {1e300};  // the task file gives no max
  l.parameter_default = {1000};
  return l;
}

loop::LoopState state(std::uint64_t k) {
  loop::LoopState s;
  s.timing.cycle = k;
  s.timing.period = k;
  s.t = static_cast<double>(k) * 1e-3;
  s.nq = 3, s.na = 2, s.ny = 2, s.nf = 6, s.ne = 0;
  for (int i = 0; i < 3; ++i) s.q[i] = static_cast<double>(k) + 0.1 * i;
  s.y[0] = -static_cast<double>(k);
  s.y_d[0] = -10;
  s.valid[0] = true;
  return s;
}

long rss_kib() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

TEST(DdsBridge, EveryStateArrivesInOrderAndJointStateHasTheRosLayout) {
  const auto net = network();
  dds::BridgeSettings bs;
  bs.network = net;
  dds::DdsBridge bridge(bs);
  dds::Participant sub(net);
  dds::Reader<tasc_msgs_msg_dds__State_> states(sub, tasc_msgs_msg_dds__State__desc,
                                                dds::topic_name(net, "state"), dds::TopicQos::state_all);
  dds::Reader<sensor_msgs_msg_dds__JointState_> joints(sub, sensor_msgs_msg_dds__JointState__desc,
                                                       dds::topic_name(net, "joint_states"),
                                                       dds::TopicQos::state_all);
  bridge.begin(layout());
  for (int i = 0; i < 500 && (states.matched() < 1 || joints.matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(states.matched(), 1) << "no discovery on loopback";
  std::uint64_t next = 0;
  int joint_samples = 0, received = 0;
  for (std::uint64_t k = 0; k < 200; ++k) {
    bridge.state(state(k));
    std::this_thread::sleep_for(std::chrono::microseconds(500));
    states.take([&](const tasc_msgs_msg_dds__State_& s) {
      // Best effort may lose one under load; it never reorders or repeats.
      EXPECT_GE(s.cycle, next) << "reordered or repeated";
      ++received;
      ASSERT_EQ(s.q._length, 3u);
      EXPECT_EQ(s.q._buffer[2], static_cast<double>(s.cycle) + 0.2);
      EXPECT_EQ(s.y._buffer[0], -static_cast<double>(s.cycle));
      EXPECT_TRUE(s.valid._buffer[0]);
      EXPECT_EQ(s.f_hat._length, 6u);
      next = s.cycle + 1;
    });
    joints.take([&](const sensor_msgs_msg_dds__JointState_& j) {
      ASSERT_EQ(j.name._length, 3u);
      EXPECT_STREQ(j.name._buffer[2], "cart.x_r");
      ASSERT_EQ(j.position._length, 3u);
      EXPECT_GT(j.header.stamp.sec, 1'600'000'000);  // wall clock, as ROS 2 stamps
      ++joint_samples;
    });
  }
  // The publisher may lag behind on a loaded machine: wait (up to 30 s, not a fixed time)
  // until it has published all 200, then for the last ones to arrive. The readers keep 256,
  // more than were sent, so what arrives late is still counted.
  for (int i = 0; i < 3000 && bridge.stats().states_published < 200; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  for (int i = 0; i < 300 && (next < 200 || joint_samples < 200); ++i) {
    states.wait(DDS_MSECS(10));
    states.take([&](const tasc_msgs_msg_dds__State_& s) {
      EXPECT_GE(s.cycle, next);
      ++received;
      next = s.cycle + 1;
    });
    joints.take([&](const sensor_msgs_msg_dds__JointState_&) { ++joint_samples; });
  }
  EXPECT_GE(next, 190u) << "the last states did not arrive";
  EXPECT_GE(received, 180) << "best effort on loopback lost more than 10 %";
  EXPECT_GT(joint_samples, 150);
  bridge.end({});
  EXPECT_EQ(bridge.error(), "");
  EXPECT_EQ(bridge.stats().states_published, 200u);
}

// Every measurement in the state (value, valid, age, the stale count), and in the diagnostics
// its valid fraction and largest age since the previous diagnostics sample.
TEST(DdsBridge, StatesCarryTheMeasurementsAndDiagnosticsTheirHealth) {
  const auto net = network();
  dds::BridgeSettings bs;
  bs.network = net;
  bs.diagnostics_period = 3600;  // one at the start, one at the end (no change in between)
  dds::DdsBridge bridge(bs);
  dds::Participant sub(net);
  dds::Reader<tasc_msgs_msg_dds__State_> states(sub, tasc_msgs_msg_dds__State__desc,
                                                dds::topic_name(net, "state"), dds::TopicQos::state_all);
  dds::Reader<tasc_msgs_msg_dds__Diagnostics_> diag(sub, tasc_msgs_msg_dds__Diagnostics__desc,
                                                    dds::topic_name(net, "diagnostics"),
                                                    dds::TopicQos::diagnostics);
  loop::LoopLayout l = layout();
  l.measurements = {"a.force_z", "b.u", "c.u"};
  l.measurement_sources = {"ft.fz", "camera.b_u", "camera.c_u"};
  bridge.begin(l);
  for (int i = 0; i < 500 && (states.matched() < 1 || diag.matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(states.matched(), 1) << "no discovery on loopback";
  // The start's diagnostics first (it counts no state), then the states.
  for (int i = 0; i < 3000 && bridge.stats().diagnostics_published < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(bridge.stats().diagnostics_published, 1u);
  constexpr std::uint64_t kStates = 100;
  const auto make = [](std::uint64_t k) {
    loop::LoopState s = state(k);
    s.nz = 3;
    s.z[0] = -static_cast<double>(k), s.z_valid[0] = true, s.z_age[0] = 0;
    s.z_valid[1] = k % 4 != 0;  // b.u: valid 3 of 4, 40 ms + k us old
    s.z[1] = s.z_valid[1] ? 0.001 * static_cast<double>(k) : 0.0;
    s.z_age[1] = s.z_valid[1] ? 0.040 + 1e-6 * static_cast<double>(k) : 0.0;
    s.z_valid[2] = false;  // c.u: never
    s.stale = static_cast<int>(k % 3);
    return s;
  };
  int received = 0;
  for (std::uint64_t k = 0; k < kStates; ++k) {
    bridge.state(make(k));
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  for (int i = 0; i < 3000 && bridge.stats().states_published < kStates; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  for (int i = 0; i < 300 && received < 90; ++i) {
    states.wait(DDS_MSECS(10));
    states.take([&](const tasc_msgs_msg_dds__State_& s) {
      ++received;
      const loop::LoopState want = make(s.cycle);
      ASSERT_EQ(s.z._length, 3u);
      ASSERT_EQ(s.z_valid._length, 3u);
      ASSERT_EQ(s.z_age._length, 3u);
      for (std::size_t m = 0; m < 3; ++m) {
        EXPECT_EQ(s.z._buffer[m], want.z[m]) << s.cycle << " " << m;
        EXPECT_EQ(s.z_valid._buffer[m], want.z_valid[m]) << s.cycle << " " << m;
        EXPECT_EQ(s.z_age._buffer[m], want.z_age[m]) << s.cycle << " " << m;
      }
      EXPECT_EQ(s.stale, static_cast<std::uint32_t>(want.stale));
    });
  }
  EXPECT_GE(received, 90) << "best effort on loopback lost more than 10 %";
  bridge.end({});
  EXPECT_EQ(bridge.error(), "");
  ASSERT_EQ(bridge.stats().states_published, kStates);
  bool last = false;  // the last diagnostics: all 100 states since the start's
  for (int i = 0; i < 3000 && !last; ++i) {
    diag.wait(DDS_MSECS(10));
    diag.take([&](const tasc_msgs_msg_dds__Diagnostics_& d) {
      if (!d.finished) return;
      last = true;
      ASSERT_EQ(d.measurements._length, 3u);
      EXPECT_STREQ(d.measurements._buffer[1], "b.u");
      ASSERT_EQ(d.measurement_health._length, 3u);
      const auto& f = d.measurement_health._buffer[0];
      const auto& b = d.measurement_health._buffer[1];
      const auto& c = d.measurement_health._buffer[2];
      EXPECT_STREQ(f.name, "a.force_z");
      EXPECT_STREQ(f.source, "ft.fz");
      EXPECT_EQ(f.states, kStates);
      EXPECT_EQ(f.valid_fraction, 1.0);
      EXPECT_EQ(f.max_age, 0.0);
      EXPECT_STREQ(b.source, "camera.b_u");
      EXPECT_EQ(b.states, kStates);
      EXPECT_EQ(b.valid, 75u);
      EXPECT_DOUBLE_EQ(b.valid_fraction, 0.75);
      EXPECT_DOUBLE_EQ(b.max_age, 0.040 + 99e-6) << "the largest age of a valid reading";
      EXPECT_EQ(c.valid, 0u);
      EXPECT_EQ(c.valid_fraction, 0.0);
      EXPECT_TRUE(std::isnan(c.max_age)) << "no valid reading: no age";
    });
  }
  EXPECT_TRUE(last) << "no last diagnostics in 30 s";
}

TEST(DdsBridge, PublisherDoesNotLeakOver1e5Samples) {
  const auto net = network();
  dds::BridgeSettings bs;
  bs.network = net;
  bs.network.ns += "/leak";
  dds::DdsBridge bridge(bs);
  dds::Participant sub(bs.network);
  dds::Reader<tasc_msgs_msg_dds__State_> states(
      sub, tasc_msgs_msg_dds__State__desc, dds::topic_name(bs.network, "state"), dds::TopicQos::state_all);
  bridge.begin(layout());
  for (int i = 0; i < 500 && states.matched() < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(states.matched(), 1);
  std::uint64_t taken = 0;
  const auto drain = [&] { taken += static_cast<std::uint64_t>(states.take([](const auto&) {})); };
  long warm = 0;
  constexpr std::uint64_t kWarm = 10'000, kTotal = 110'000;
  for (std::uint64_t k = 0; k < kTotal; ++k) {
    bridge.state(state(k));
    if (k % 256 == 255) {  // the bridge's ring holds 1024: let the publisher keep up
      // Up to 10 s (not 0.2): a publisher starved by the machine's load must not overflow it.
      for (int i = 0;
           i < 100'000 && bridge.stats().states_published + bridge.stats().states_dropped + 256 < k; ++i)
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      drain();
    }
    if (k == kWarm) warm = rss_kib();
  }
  for (int i = 0; i < 200 && bridge.stats().states_published + bridge.stats().states_dropped < kTotal; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  drain();
  const long grown = rss_kib() - warm;
  bridge.end({});
  const auto st = bridge.stats();
  EXPECT_EQ(st.states_published + st.states_dropped, kTotal);
  EXPECT_GT(st.states_published, kTotal * 9 / 10) << "the publisher fell far behind";
  // Best effort over UDP at full speed loses some on the way; the subscriber must see many.
  EXPECT_GT(taken, kTotal / 10) << "the subscriber saw too few";
  EXPECT_LT(grown, 1024) << "resident memory grew by " << grown << " KiB over " << kTotal - kWarm
                         << " samples";
  std::printf("resident memory growth over %llu samples: %ld KiB\n",
              static_cast<unsigned long long>(kTotal - kWarm), grown);
}

// ----- validation ------------------------------------------------------------------------------------
TEST(CommandValidation, AcceptsAWholeCommandAsFixedSizeChanges) {
  dds::CommandRequest c;
  c.mode = 2;
  c.references = {{"a.force_z", -8}};
  c.reference_rates = {{"b.u", INFINITY}};
  c.weights = {{"b.u", 0}};
  c.parameters = {{"a.kz", 500}};
  const auto v = dds::validate(c, layout(), {});
  ASSERT_TRUE(v.accepted) << v.reason;
  EXPECT_EQ(v.command.mode, 2);
  ASSERT_EQ(v.command.count, 4);
  EXPECT_EQ(v.command.changes[0].kind, loop::LoopChange::reference);
  EXPECT_EQ(v.command.changes[3].index, 3) << "a parameter change carries its index into P";
}

TEST(CommandValidation, EachReasonIsNamedAndNothingIsKept) {
  const auto reason = [](dds::CommandRequest c) {
    const auto v = dds::validate(c, layout(), {});
    EXPECT_FALSE(v.accepted);
    EXPECT_EQ(v.command.count, 0) << "a rejected command carries no change";
    return v.reason;
  };
  dds::CommandRequest c;
  EXPECT_EQ(reason(c), "malformed: the command changes nothing");
  c.mode = 4;
  EXPECT_EQ(reason(c).rfind("malformed: mode 4", 0), 0u);
  c = {};
  c.gains = {{"b.u", 1}, {"b.u", 2}};
  EXPECT_EQ(reason(c), "malformed: gain 'b.u' is given twice");
  c = {};
  c.gains = {{"", 1}};
  EXPECT_EQ(reason(c), "malformed: gain: an empty name");
  c = {};
  c.references = {{"a.force_z", -9}, {"b.u", NAN}};
  EXPECT_EQ(reason(c), "non-finite: reference 'b.u' = nan");
  c = {};
  c.reference_rates = {{"b.u", -1}};
  EXPECT_EQ(reason(c).rfind("out of limits: reference rate 'b.u'", 0), 0u);
  c = {};
  c.references = {{"a.force_z", -10 + 20.1}};
  EXPECT_EQ(reason(c).rfind("out of limits: reference 'a.force_z' = 10.1 is outside -30 .. 10 N", 0), 0u);
  c = {};
  c.parameters = {{"a.kz", -1}};
  EXPECT_EQ(reason(c).rfind("out of limits: parameter 'a.kz' = -1", 0), 0u);
  c = {};
  c.weights = {{"z.none", 0}};
  EXPECT_EQ(reason(c).rfind("unknown name: weight 'z.none'", 0), 0u);
  c = {};
  for (int i = 0; i < 65; ++i) c.gains.push_back({"g" + std::to_string(i), 1});
  EXPECT_EQ(reason(c).rfind("malformed: 65 changes", 0), 0u);
}

TEST(CommandValidation, EveryParameterHasAFiniteRange) {
  // No max in the task file (the compiler's 1e300): the default 1000 + 10 x 1000.
  const auto reason = [](double value) {
    dds::CommandRequest c;
    c.parameters = {{"a.kz", value}};
    const auto v = dds::validate(c, layout(), {});
    return v.accepted ? std::string("accepted") : v.reason;
  };
  EXPECT_EQ(reason(1e300),
            "out of limits: parameter 'a.kz' = 1e+300 is outside 0 .. 11000 (max: the default 1000 -/+ 10 x "
            "|default|, the task file gives none)");
  EXPECT_EQ(reason(11000), "accepted");
  EXPECT_EQ(reason(0), "accepted");
  EXPECT_NE(reason(11000.001), "accepted");
  EXPECT_NE(reason(-1e-9), "accepted");
  // The range itself: finite task bounds are kept, open ones fall back around the default.
  auto r = dds::parameter_range(0.001, 1e300, 0.1);
  EXPECT_TRUE(r.min_from_task && !r.max_from_task);
  EXPECT_DOUBLE_EQ(r.min, 0.001);
  EXPECT_DOUBLE_EQ(r.max, 1.1);
  r = dds::parameter_range(-1e300, 1e300, 0);
  EXPECT_DOUBLE_EQ(r.min, -10);
  EXPECT_DOUBLE_EQ(r.max, 10);
  r = dds::parameter_range(-INFINITY, 2, -3);
  EXPECT_DOUBLE_EQ(r.min, -33);
  EXPECT_DOUBLE_EQ(r.max, 2);
  r = dds::parameter_range(1, 5, 2);  // finite (as the compiler will give every parameter)
  EXPECT_TRUE(r.min_from_task && r.max_from_task);
  EXPECT_DOUBLE_EQ(r.min, 1);
  EXPECT_DOUBLE_EQ(r.max, 5);
}

/// The local IPv4 addresses of this process's UDP sockets (/proc/net/udp, by socket inode).
std::vector<std::string> udp_addresses() {
  std::set<std::string> inodes;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const std::string t = std::filesystem::read_symlink(e.path(), ec).string();
    if (!ec && t.rfind("socket:[", 0) == 0) inodes.insert(t.substr(8, t.size() - 9));
  }
  std::vector<std::string> out;
  std::ifstream f("/proc/net/udp");
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::string sl, local, remote, st, queues, tr, retr, uid, timeout, inode;
    in >> sl >> local >> remote >> st >> queues >> tr >> retr >> uid >> timeout >> inode;
    if (!inodes.count(inode)) continue;
    const unsigned a =
        static_cast<unsigned>(std::stoul(local.substr(0, 8), nullptr, 16));  // host order of the
    char b[32];                                                              // kernel's hex
    std::snprintf(b, sizeof b, "%u.%u.%u.%u:%lu", a & 255, (a >> 8) & 255, (a >> 16) & 255, a >> 24,
                  std::stoul(local.substr(9), nullptr, 16));
    out.emplace_back(b);
  }
  return out;
}

TEST(DdsNetwork, TheBuiltInConfigurationBindsEverySocketToLoopback) {
  const auto before = udp_addresses();
  ASSERT_TRUE(before.empty()) << "this test process has UDP sockets already";
  dds::NetworkSettings n = network();
  n.domain_id += 2;  // a domain of its own in this process
  {
    dds::Participant p(n);
    const auto socks = udp_addresses();
    ASSERT_GE(socks.size(), 2u) << "Cyclone opened no sockets?";
    for (const auto& s : socks) EXPECT_EQ(s.rfind("127.0.0.1:", 0), 0u) << "bound to " << s;
  }
  EXPECT_EQ(dds::bind_address(n), htonl(INADDR_LOOPBACK));
  // --dds-interface: that interface's address (lo's here: no traffic leaves the machine).
  n.interface = "lo";
  n.domain_id += 1;
  EXPECT_EQ(dds::bind_address(n), htonl(INADDR_LOOPBACK)) << "an interface's own address";
  {
    dds::Participant p(n);  // Cyclone 0.10.2 refused the configuration before (ParticipantIndex)
    const auto socks = udp_addresses();
    ASSERT_GE(socks.size(), 2u);
    for (const auto& s : socks) EXPECT_EQ(s.rfind("127.0.0.1:", 0), 0u) << "bound to " << s;
  }
  n.config = "<CycloneDDS/>";
  EXPECT_EQ(dds::bind_address(n), 0u) << "a configuration of the user's is used as is";
}

TEST(DdsNetwork, DefaultConfigurationIsLoopbackWithoutMulticast) {
  dds::NetworkSettings n;
  const std::string c = dds::network_config(n);
  EXPECT_NE(c.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
  EXPECT_NE(c.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  n.interface = "eth0";
  EXPECT_NE(dds::network_config(n).find("name=\"eth0\""), std::string::npos);
  n.interface = "a\"b";
  EXPECT_THROW(dds::network_config(n), std::invalid_argument);
  n.domain_id = 300;
  EXPECT_THROW(dds::Participant p(n), std::invalid_argument);
  EXPECT_EQ(dds::topic_name({}, "state"), "rt/tasc/state");
}

TEST(DdsNetwork, AFailedCallNamesItAndCycloneReason) {
  dds::NetworkSettings n = network();
  n.config = "<CycloneDDS><Domain><General><NoSuchSetting>1</NoSuchSetting></General></Domain></CycloneDDS>";
  n.domain_id = n.domain_id + 1;
  try {
    dds::Participant p(n);
    FAIL() << "a bad configuration was accepted";
  } catch (const dds::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("dds_create_domain"), std::string::npos) << e.what();
    EXPECT_LT(e.code(), 0);
  }
}

}  // namespace
