// Measurements from another process over DDS (docs/dds.md, "Measurement input"): the
// DdsMeasurementInput (a hal::MeasurementSource) with real Cyclone DDS on loopback and a
// publisher on a participant of its own. Round trip of values, validity and stamps; each kind of
// bad sample rejected and counted while the last good one stays; latest sample wins, never torn;
// sample() allocation-free on the reading thread while samples arrive. Plus the triple buffer.
//
// No timing assumptions: best effort may lose a sample, so a test that needs one to arrive sends
// it again until the receiver's counters show it (generous bounds, 30-60 s), and asserts only on
// counts and contents the test controls.
#include <gtest/gtest.h>
#include <tasc/dds/bridge.hpp>
#include <tasc/dds/endpoint.hpp>
#include <tasc/dds/latest_value.hpp>
#include <tasc/dds/measurement.hpp>
#include <tasc/dds/run_inputs.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/realtime/rt_setup.hpp>

#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <tasc/realtime/allocation_counter.hpp>
#include "dds_test_network.hpp"
#include "tasc_msgs.h"

namespace {

using namespace tasc;
using dds::MeasurementRejection;
using Sample = tasc_msgs_msg_dds__Measurement_;
using Value = tasc_msgs_msg_dds__MeasurementValue_;

dds::NetworkSettings network() {
  return test::dds_test_network("meas", 153);
}

dds::MeasurementStream stream(std::vector<std::string> values, std::string sensor = "camera") {
  dds::MeasurementStream s;
  s.network = network();
  s.sensor = std::move(sensor);
  s.values = std::move(values);
  return s;
}

std::vector<std::string> names(int n, const std::string& prefix = "x") {
  std::vector<std::string> v;
  for (int k = 0; k < n; ++k) v.push_back(prefix + std::to_string(k));
  return v;
}

/// Polls `done` every 5 ms up to `seconds`; true once it holds.
bool wait_until(const std::function<bool()>& done, double seconds = 30) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

/// Calls `send` every 20 ms until `done` (best effort: a sample may be lost), 30 s at most.
bool send_until(const std::function<void()>& send, const std::function<bool()>& done) {
  for (int i = 0; i < 1500; ++i) {
    send();
    if (wait_until(done, 0.02)) return true;
  }
  return false;
}

std::string start(dds::DdsMeasurementInput& in) {
  std::string error;
  if (!in.start(error)) return error.empty() ? "start failed without a reason" : error;
  return "";
}

/// A raw writer on a measurement topic: one value `name` = 1 per frame from "camera", stamped now.
struct OneValueWriter {
  OneValueWriter(dds::Participant& p, const std::string& topic)
      : w(p, tasc_msgs_msg_dds__Measurement__desc, topic, dds::TopicQos::measurement) {}
  void write(const char* name) {
    Value v{const_cast<char*>(name), 1.0, true};
    Sample x{};
    x.source = const_cast<char*>("camera");
    x.stamp_ns = realtime::monotonic_ns();
    x.frame = ++frame;
    x.values = {1, 1, &v, false};
    w.write(x);
  }
  dds::Writer<Sample> w;
  std::uint64_t frame = 0;
};

using Diagnostics = tasc_msgs_msg_dds__Diagnostics_;

/// A bridge of a "demo" task (diagnostics every 50 ms) and a reader of its diagnostics on `p`.
struct DiagnosticsBridge {
  DiagnosticsBridge(dds::BridgeSettings bs, dds::Participant& p)
      : bridge([&bs] {
          bs.diagnostics_period = 0.05;
          return bs;
        }()),
        diag(p, tasc_msgs_msg_dds__Diagnostics__desc, dds::topic_name(bs.network, "diagnostics"),
             dds::TopicQos::diagnostics) {
    loop::LoopLayout layout;
    layout.task = "demo";
    layout.rate = 1000;
    bridge.begin(layout);
  }
  /// Takes diagnostics samples for up to 30 s until `use` returns true for one; false if none did.
  bool until(const std::function<bool(const Diagnostics&)>& use) {
    bool done = false;
    for (int i = 0; i < 3000 && !done; ++i) {
      diag.wait(DDS_MSECS(10));
      diag.take([&](const Diagnostics& d) { done = done || use(d); });
    }
    return done;
  }
  dds::DdsBridge bridge;
  dds::Reader<Diagnostics> diag;
};

// ----- configuration ---------------------------------------------------------------------------

void expect_invalid(const dds::MeasurementStream& s, const std::string& fragment) {
  try {
    dds::DdsMeasurementInput in({s});
    ADD_FAILURE() << "accepted a stream that should be rejected with '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(DdsMeasurement, SettingsErrorsNameTheField) {
  expect_invalid(stream({"u0"}, ""), "sensor: '' is not a name");
  expect_invalid(stream({"u0"}, "my camera"), "sensor: 'my camera' is not a name");
  expect_invalid(stream({}), "sensor 'camera': values: none");
  expect_invalid(stream({"u0", "v0", "u0"}), "values[2]: 'u0' is already values[0]");
  expect_invalid(stream({"u0", ""}), "values[1]: empty name");
  expect_invalid(stream(names(65)), "values: 65 names, at most 64");
  auto s = stream({"u0"});
  s.topic = "/vision/features";
  expect_invalid(s, "topic: '/vision/features' is not a topic name");
  s.topic = "vision features";
  expect_invalid(s, "topic: 'vision features' is not a topic name");
  s = stream({"u0"});
  s.network.ns = "";
  expect_invalid(s, "namespace");
  try {
    dds::DdsMeasurementInput in({stream({"u0"}), -1});
    ADD_FAILURE() << "a negative max_future_ns was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_future_ns: -1 is negative"), std::string::npos) << e.what();
  }

  s = stream({"u0"});
  s.topic = "vision/features";
  dds::DdsMeasurementInput ok({s});
  EXPECT_EQ(ok.topic(), "rt/" + s.network.ns + "/vision/features");
  EXPECT_EQ(ok.name(), "camera");
  ASSERT_EQ(ok.value_count(), 1);
  EXPECT_EQ(ok.value_name(0), "u0");
  EXPECT_EQ(dds::DdsMeasurementInput({stream({"u0"})}).topic(),
            "rt/" + s.network.ns + "/measurements/camera");

  // A domain DDS cannot create: start() says so, naming the sensor; nothing crashes.
  s.network.domain_id = 300;
  dds::DdsMeasurementInput bad({s});
  const std::string error = start(bad);
  EXPECT_NE(error.find("sensor 'camera'"), std::string::npos) << error;
  EXPECT_NE(error.find("domain id 300"), std::string::npos) << error;
}

TEST(DdsMeasurement, PublisherRefusesBadFrames) {
  dds::DdsMeasurementPublisher pub(stream({"u0", "v0"}));
  const std::array<double, 2> v{1, 2};
  const std::array<bool, 2> valid{true, false};
  const std::array<double, 2> nan{1, std::numeric_limits<double>::quiet_NaN()};
  const std::array<double, 1> one{1};
  EXPECT_THROW(pub.publish(0, v), std::invalid_argument);
  EXPECT_THROW(pub.publish(1, one), std::invalid_argument);
  EXPECT_THROW(pub.publish(1, nan), std::invalid_argument);
  EXPECT_EQ(pub.publish(1, nan, valid), 1u) << "an invalid value's number is not looked at";
  EXPECT_EQ(pub.publish(2, v), 2u);
}

// ----- round trip ------------------------------------------------------------------------------

TEST(DdsMeasurement, ValuesValidityAndStampsRoundTrip) {
  const auto s = stream({"u0", "v0", "u1", "v1"});
  dds::DdsMeasurementInput in({s});
  std::array<hal::MeasurementReading, 4> r;
  r.fill({7, 7, true});
  in.sample(0, r);  // before start and before any sample: all invalid
  for (const auto& x : r) {
    EXPECT_FALSE(x.valid);
    EXPECT_EQ(x.stamp_ns, 0);
  }
  ASSERT_EQ(start(in), "");
  dds::DdsMeasurementPublisher pub(s);
  EXPECT_EQ(pub.topic(), in.topic());

  // Point 1 (u1, v1) out of view: invalid, its numbers not looked at.
  const std::array<double, 4> v{320.5, -12.25, std::numeric_limits<double>::quiet_NaN(), 1e300};
  const std::array<bool, 4> valid{true, true, false, false};
  std::map<std::uint64_t, std::int64_t> stamps;  // frame -> capture stamp
  ASSERT_TRUE(send_until(
      [&] {
        const std::int64_t stamp = realtime::monotonic_ns() - 40'000'000;  // captured 40 ms ago
        stamps[pub.publish(stamp, v, valid)] = stamp;
      },
      [&] { return in.stats().accepted >= 1; }));
  const auto st = in.stats();
  in.sample(realtime::monotonic_ns(), r);
  ASSERT_TRUE(stamps.count(st.last_frame)) << st.last_frame;
  const std::int64_t stamp = stamps[st.last_frame];
  EXPECT_EQ(st.last_stamp_ns, stamp);
  EXPECT_EQ(r[0].value, 320.5);
  EXPECT_EQ(r[1].value, -12.25);
  EXPECT_TRUE(r[0].valid);
  EXPECT_TRUE(r[1].valid);
  EXPECT_FALSE(r[2].valid);
  EXPECT_FALSE(r[3].valid);
  EXPECT_EQ(r[2].value, 0) << "an invalid value reads 0, never NaN";
  for (const auto& x : r) EXPECT_EQ(x.stamp_ns, stamp);
  EXPECT_EQ(st.rejected_total(), 0u) << st.last_rejection;
  EXPECT_EQ(st.received, st.accepted);
  EXPECT_EQ(st.error, "");

  // A span longer than the source's values: the extra readings are invalid.
  std::array<hal::MeasurementReading, 6> wide;
  wide.fill({7, 7, true});
  in.sample(0, wide);
  EXPECT_EQ(wide[0].value, 320.5);
  EXPECT_FALSE(wide[4].valid);
  EXPECT_FALSE(wide[5].valid);

  // stop() deletes the reader; the last sample stays readable; start() again works.
  in.stop();
  in.sample(0, r);
  EXPECT_EQ(r[0].value, 320.5);
  ASSERT_EQ(start(in), "");
  in.stop();
}

// ----- rejections ------------------------------------------------------------------------------

TEST(DdsMeasurement, EachKindOfBadSampleIsRejectedAndCounted) {
  const auto s = stream({"u0", "v0"});
  dds::DdsMeasurementInput in({s});
  ASSERT_EQ(start(in), "");
  dds::Participant p(s.network);
  dds::Writer<Sample> w(p, tasc_msgs_msg_dds__Measurement__desc, in.topic(), dds::TopicQos::measurement);

  std::uint64_t frame = 0;
  auto write = [&](const char* source, std::int64_t stamp, std::vector<Value> values) {
    Sample x{};
    x.source = const_cast<char*>(source);
    x.stamp_ns = stamp;
    x.frame = ++frame;
    x.values._buffer = values.data();
    x.values._length = x.values._maximum = static_cast<std::uint32_t>(values.size());
    x.values._release = false;
    w.write(x);
  };
  auto value = [](const char* name, double v, bool valid = true) {
    return Value{const_cast<char*>(name), v, valid};
  };

  // A good sample first: it must survive every bad one.
  const std::int64_t good_stamp = realtime::monotonic_ns();
  ASSERT_TRUE(send_until(
      [&] {
        write("camera", good_stamp, {value("u0", 10), value("v0", 20)});
      },
      [&] { return in.stats().accepted >= 1; }));
  std::array<hal::MeasurementReading, 2> good;
  in.sample(0, good);
  ASSERT_EQ(good[0].value, 10);

  struct Case {
    MeasurementRejection kind;
    std::function<void()> send;
    std::string fragment;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::vector<Value> too_many;
  static const auto many = names(65, "u");
  for (const auto& n : many) too_many.push_back(value(n.c_str(), 1));
  const std::vector<Case> cases = {
      {MeasurementRejection::wrong_source,
       [&] { write("lidar", realtime::monotonic_ns(), {value("u0", 1)}); }, "source 'lidar' is not 'camera'"},
      {MeasurementRejection::too_many_values, [&] { write("camera", realtime::monotonic_ns(), too_many); },
       "65 values, at most 64"},
      {MeasurementRejection::unknown_name,
       [&] {
         write("camera", realtime::monotonic_ns(), {value("u0", 1), value("w9", 2)});
       },
       "value 'w9' is not configured"},
      {MeasurementRejection::duplicate_name,
       [&] {
         write("camera", realtime::monotonic_ns(), {value("u0", 1), value("u0", 2)});
       },
       "value 'u0' twice"},
      {MeasurementRejection::not_finite,
       [&] {
         write("camera", realtime::monotonic_ns(), {value("u0", 1), value("v0", nan)});
       },
       "value 'v0' is nan"},
      {MeasurementRejection::not_finite,
       [&] { write("camera", realtime::monotonic_ns(), {value("u0", -inf)}); }, "value 'u0' is -inf"},
      {MeasurementRejection::stamp_missing, [&] { write("camera", 0, {value("u0", 1)}); },
       "stamp_ns 0 (not > 0)"},
      {MeasurementRejection::stamp_missing, [&] { write("camera", -5, {value("u0", 1)}); },
       "stamp_ns -5 (not > 0)"},
      {MeasurementRejection::stamp_future,
       [&] { write("camera", realtime::monotonic_ns() + 10'000'000'000, {value("u0", 1)}); },
       "later than this host's CLOCK_MONOTONIC"},
      {MeasurementRejection::stamp_older, [&] { write("camera", good_stamp - 1, {value("u0", 1)}); },
       "is not newer than the newest accepted sample's"},
      // The same stamp again: the loop could not tell it for a new sample (fresh = a new stamp).
      {MeasurementRejection::stamp_older, [&] { write("camera", good_stamp, {value("u0", 2)}); },
       "is not newer than the newest accepted sample's"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(dds::to_string(c.kind)) + ": " + c.fragment);
    const auto before = in.stats();
    ASSERT_TRUE(
        send_until(c.send, [&] { return in.stats().rejected_count(c.kind) > before.rejected_count(c.kind); }))
        << "never counted; last rejection: " << in.stats().last_rejection;
    const auto after = in.stats();
    EXPECT_NE(after.last_rejection.find(std::string("(") + dds::to_string(c.kind) + ")"), std::string::npos)
        << after.last_rejection;
    EXPECT_NE(after.last_rejection.find(c.fragment), std::string::npos) << after.last_rejection;
    EXPECT_NE(after.last_rejection.find("sensor 'camera'"), std::string::npos) << after.last_rejection;
    EXPECT_EQ(after.accepted, before.accepted);
    for (int k = 0; k < dds::kMeasurementRejections; ++k) {
      if (k == static_cast<int>(c.kind)) continue;
      EXPECT_EQ(after.rejected[static_cast<std::size_t>(k)], before.rejected[static_cast<std::size_t>(k)])
          << dds::to_string(static_cast<MeasurementRejection>(k));
    }
    EXPECT_EQ(after.received, after.accepted + after.rejected_total());
    std::array<hal::MeasurementReading, 2> r;
    in.sample(0, r);
    EXPECT_EQ(r[0].value, 10) << "a rejected sample never reaches the cycle";
    EXPECT_EQ(r[1].value, 20);
    EXPECT_EQ(r[0].stamp_ns, good_stamp);
  }

  // Accepted: a subset of the names (the others read invalid), and an invalid NaN.
  const auto before = in.stats();
  ASSERT_TRUE(send_until([&] { write("camera", realtime::monotonic_ns(), {value("v0", nan, false)}); },
                         [&] { return in.stats().accepted > before.accepted; }));
  std::array<hal::MeasurementReading, 2> r;
  in.sample(0, r);
  EXPECT_FALSE(r[0].valid) << "u0 was not in the sample";
  EXPECT_FALSE(r[1].valid);
  EXPECT_EQ(r[1].value, 0);
  EXPECT_GT(r[0].stamp_ns, good_stamp);
  EXPECT_EQ(in.stats().error, "");
}

TEST(DdsMeasurement, TheBridgeDiagnosticsCarryTheInputCounters) {
  const auto s = stream({"u0"});
  dds::DdsMeasurementInput in({s});
  ASSERT_EQ(start(in), "");
  dds::Participant p(s.network);
  OneValueWriter w(p, in.topic());
  ASSERT_TRUE(send_until([&] { w.write("u0"); }, [&] { return in.stats().accepted >= 1; }));
  ASSERT_TRUE(send_until([&] { w.write("w9"); },
                         [&] { return in.stats().rejected_count(MeasurementRejection::unknown_name) >= 1; }));

  dds::BridgeSettings bs;
  bs.network = s.network;
  bs.measurement_inputs = {&in};
  DiagnosticsBridge b(bs, p);
  // A sample still on its way may be counted after any snapshot: the counts are compared with
  // what the test sent (at least one each) and with each other (one snapshot), not with a copy.
  const bool seen = b.until([&](const Diagnostics& d) {
    EXPECT_EQ(d.measurement_inputs._length, 1u);
    if (d.measurement_inputs._length != 1) return true;
    const auto& m = d.measurement_inputs._buffer[0];
    EXPECT_STREQ(m.sensor, "camera");
    EXPECT_EQ(std::string(m.topic), in.topic());
    EXPECT_GE(m.accepted, 1u);
    EXPECT_GE(m.unknown_name, 1u);
    EXPECT_EQ(m.rejected, m.unknown_name);
    EXPECT_EQ(m.not_finite + m.stamp_future + m.stamp_older + m.wrong_source, 0u);
    EXPECT_EQ(m.received, m.accepted + m.rejected);
    EXPECT_GE(m.last_frame, 1u);
    EXPECT_LE(m.received, w.frame) << "more received than the test sent";
    EXPECT_GT(m.last_stamp_ns, 0);
    EXPECT_NE(std::string(m.last_rejection).find("value 'w9' is not configured"), std::string::npos)
        << m.last_rejection;
    return true;
  });
  b.bridge.end({});
  EXPECT_TRUE(seen) << "no diagnostics in 30 s";
  EXPECT_EQ(b.bridge.error(), "");
}

// `tasc run`: the inputs are made by measurement_input_factory() and owned by the hardware; the
// bridge reads them through the registry they are in while they live.
TEST(DdsMeasurement, TheRegistryHandsTheBridgeTheInputsTheHardwareOwns) {
  const auto net = network();
  auto registry = std::make_shared<dds::MeasurementInputRegistry>();
  const loop::SourceFactory make = dds::measurement_input_factory(net, registry);
  hal::SensorConfig sc;
  sc.name = "camera";
  sc.kind = hal::SensorKind::dds;
  try {
    (void)make(sc);
    ADD_FAILURE() << "a dds sensor without values was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sensor 'camera' (kind dds) lists no values"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(registry->size(), 0u) << "a rejected sensor is not in it";
  sc.value_names = {"u0"};
  std::unique_ptr<hal::MeasurementSource> source = make(sc);  // what the hardware holds
  ASSERT_EQ(registry->size(), 1u);
  std::string error;
  ASSERT_TRUE(source->start(error)) << error;
  const std::string topic = registry->snapshot().at(0).topic;
  EXPECT_EQ(topic, dds::topic_name(net, "measurements/camera"));

  dds::Participant p(net);
  OneValueWriter w(p, topic);
  const auto counters = [&] { return registry->snapshot().at(0).stats; };
  ASSERT_TRUE(send_until([&] { w.write("u0"); }, [&] { return counters().accepted >= 1; }));
  ASSERT_TRUE(send_until([&] { w.write("nope"); },
                         [&] { return counters().rejected_count(MeasurementRejection::unknown_name) >= 1; }));

  dds::BridgeSettings bs;
  bs.network = net;
  bs.input_registry = registry;
  DiagnosticsBridge b(bs, p);
  const bool seen = b.until([&](const Diagnostics& d) {
    if (d.measurement_inputs._length == 0) return false;
    EXPECT_EQ(d.measurement_inputs._length, 1u);
    const auto& m = d.measurement_inputs._buffer[0];
    EXPECT_STREQ(m.sensor, "camera");
    EXPECT_EQ(std::string(m.topic), topic);
    EXPECT_GE(m.accepted, 1u);
    EXPECT_GE(m.unknown_name, 1u);
    EXPECT_EQ(m.received, m.accepted + m.rejected);
    EXPECT_NE(std::string(m.last_rejection).find("value 'nope' is not configured"), std::string::npos)
        << m.last_rejection;
    return true;
  });
  EXPECT_TRUE(seen) << "no diagnostics with the input in 30 s";
  // The hardware lets go of its source: it leaves the registry, the bridge goes on without it.
  source.reset();
  EXPECT_EQ(registry->size(), 0u);
  EXPECT_TRUE(registry->snapshot().empty());
  b.bridge.end({});
  EXPECT_EQ(b.bridge.error(), "");
  const bool last = b.until([](const Diagnostics& d) {  // the run's last diagnostics: the input is gone
    if (!d.finished) return false;
    EXPECT_EQ(d.measurement_inputs._length, 0u);
    return true;
  });
  EXPECT_TRUE(last) << "no last diagnostics in 30 s";
}

// ----- latest wins, never torn -----------------------------------------------------------------

TEST(DdsMeasurement, TripleBufferLatestWins) {
  dds::LatestValue<std::array<int, 4>> b;
  EXPECT_EQ(b.read()[0], 0) << "before the first value: T{}";
  for (int i = 1; i <= 3; ++i) {
    b.back().fill(i);
    b.publish();
  }
  EXPECT_EQ(b.read()[0], 3) << "three published without a read: the reader gets the last";
  EXPECT_EQ(b.read()[3], 3) << "no new value: the same one again";
  b.back().fill(4);  // filled, not published: invisible
  EXPECT_EQ(b.read()[0], 3);
  b.publish();
  EXPECT_EQ(b.read()[0], 4);
  for (int i = 5; i <= 100; ++i) {
    b.back().fill(i);
    b.publish();
    if (i % 7 == 0) {
      EXPECT_EQ(b.read()[2], i);
    }
  }
  EXPECT_EQ(b.read()[1], 100);
}

TEST(DdsMeasurement, TripleBufferIsNeverTornAndNeverGoesBack) {
  // One thread publishes values whose 64 words all equal a counter, as fast as it can, until
  // the reader has seen kChanges distinct values; the reader checks every read.
  using V = std::array<std::uint64_t, 64>;
  dds::LatestValue<V> b;
  constexpr std::uint64_t kChanges = 20'000;
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; !stop.load(std::memory_order_relaxed); ++i) {
      b.back().fill(i);
      b.publish();
    }
  });
  std::uint64_t reads = 0, torn = 0, backwards = 0, changes = 0, last = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (changes < kChanges && (reads % 1024 != 0 || std::chrono::steady_clock::now() < end)) {
    const V& v = b.read();
    ++reads;
    for (auto x : v) torn += x != v[0];
    if (v[0] < last) ++backwards;
    if (v[0] != last) ++changes;
    last = v[0];
  }
  stop = true;
  writer.join();
  EXPECT_GE(changes, kChanges) << "in 60 s";
  EXPECT_EQ(torn, 0u) << "words differing from their value's first word, in " << reads << " reads";
  EXPECT_EQ(backwards, 0u);
  std::printf("[ info ] %llu reads, %llu distinct values seen\n", static_cast<unsigned long long>(reads),
              static_cast<unsigned long long>(changes));
}

/// Publishes frames whose values all equal the frame number (stamp: base + frame) until `stop`.
struct FramePublisher {
  FramePublisher(const dds::MeasurementStream& s, std::int64_t base) : pub(s), base(base) {
    thread = std::thread([this, n = s.values.size()] {
      std::vector<double> v(n);
      for (std::uint64_t f = 1; !stop; ++f) {
        for (auto& x : v) x = static_cast<double>(f);
        pub.publish(this->base + static_cast<std::int64_t>(f), v);
        published = f;
        if (f % 16 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // a fast camera
      }
    });
  }
  ~FramePublisher() {
    stop = true;
    thread.join();
  }
  dds::DdsMeasurementPublisher pub;
  std::int64_t base;
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> published{0};
  std::thread thread;
};

TEST(DdsMeasurement, SamplesArrivingWhileTheCycleReadsAreNeverMixed) {
  const auto s = stream(names(64, "p"));
  dds::DdsMeasurementInput in({s});
  ASSERT_EQ(start(in), "");
  const std::int64_t base = realtime::monotonic_ns() - 10'000'000'000;
  FramePublisher pub(s, base);
  std::array<hal::MeasurementReading, 64> r;
  std::uint64_t reads = 0, torn = 0, backwards = 0, changes = 0;
  double last = 0;
  constexpr std::uint64_t kChanges = 200;  // distinct frames the reader must see
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (changes < kChanges && std::chrono::steady_clock::now() < end) {
    in.sample(0, r);
    ++reads;
    if (!r[0].valid) continue;  // nothing yet
    for (const auto& x : r) {
      torn += x.value != r[0].value || x.stamp_ns != r[0].stamp_ns || !x.valid;
    }
    torn += r[0].stamp_ns != base + static_cast<std::int64_t>(r[0].value);
    if (r[0].value < last) ++backwards;
    if (r[0].value != last) ++changes;
    last = r[0].value;
  }
  const auto st = in.stats();
  EXPECT_GE(changes, kChanges) << "in 60 s: " << pub.published << " published, " << st.accepted
                               << " accepted";
  EXPECT_EQ(torn, 0u) << "of " << reads << " reads";
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(st.rejected_total(), 0u) << st.last_rejection;
  std::printf("[ info ] %llu reads, %llu frames seen, %llu published, %llu accepted\n",
              static_cast<unsigned long long>(reads), static_cast<unsigned long long>(changes),
              static_cast<unsigned long long>(pub.published.load()),
              static_cast<unsigned long long>(st.accepted));
}

TEST(DdsMeasurement, SampleDoesNotAllocateWhileSamplesArrive) {
  const auto s = stream(names(16, "u"));
  dds::DdsMeasurementInput in({s});
  ASSERT_EQ(start(in), "");
  FramePublisher pub(s, realtime::monotonic_ns() - 10'000'000'000);
  ASSERT_TRUE(wait_until([&] { return in.stats().accepted >= 1; }, 60));
  std::array<hal::MeasurementReading, 16> r;
  constexpr int kChanges = 100;
  int changes = 0;
  long reads = 0;
  tasc::realtime::AllocationCounts counts;
  {
    tasc::realtime::AllocationGuard guard;
    double last = 0;
    const std::int64_t end = realtime::monotonic_ns() + 60'000'000'000;
    while (changes < kChanges && realtime::monotonic_ns() < end) {
      in.sample(0, r);
      ++reads;
      if (r[0].value != last) ++changes;
      last = r[0].value;
    }
    counts = guard.counts();
  }
  EXPECT_GE(changes, kChanges) << "samples must arrive while the cycle side reads";
  EXPECT_EQ(counts.allocations, 0) << "sample() allocated (" << reads << " reads)";
  EXPECT_EQ(counts.deallocations, 0);
}

}  // namespace
