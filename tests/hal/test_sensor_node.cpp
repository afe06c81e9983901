// CANopen sensor nodes: CiA 301 decoding of each type with scale, offset and byte offset; the
// valid range, REAL32 NaN, a frozen value; and over the in-memory bus (the master and the
// CanopenBackend against simulated drives and a simulated sensor node, a simulated clock):
// the values reach RobotHardware::measurement() stamped with their reception time, a silent
// node goes invalid within its max age and comes back, heartbeat loss and EMCY make its
// values invalid or are a fault (quick stop to every drive in that cycle) as configured, and
// read() does not allocate.
#include <gtest/gtest.h>
#include <tasc/hal/canopen/sensor_node.hpp>
#include <tasc/hal/canopen/simulated_drive.hpp>
#include <tasc/hal/canopen_backend.hpp>
#include <tasc/realtime/allocation_counter.hpp>

#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {
using namespace tasc::hal;
using namespace tasc::hal::canopen;

constexpr std::int64_t kMs = 1'000'000;

CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  for (const auto b : bytes) f.data[f.len++] = b;
  return f;
}

TEST(SensorDecoding, EveryTypeLittleEndianAtItsByteOffset) {
  // -200 = 0xFF38 at byte 1; 0x12345678 at byte 3 (INTEGER32 and UNSIGNED32 of the same bits).
  const CanFrame f = frame(0x194, {0xAA, 0x38, 0xFF, 0x78, 0x56, 0x34, 0x12, 0xBB});
  EXPECT_EQ(decode_sensor_value(f, 1, SensorValueType::integer16), -200.0);
  EXPECT_EQ(decode_sensor_value(f, 1, SensorValueType::unsigned16), 65336.0);
  EXPECT_EQ(decode_sensor_value(f, 3, SensorValueType::integer32), 305419896.0);
  EXPECT_EQ(decode_sensor_value(f, 3, SensorValueType::unsigned32), 305419896.0);
  const CanFrame n = frame(0x194, {0x00, 0x00, 0x00, 0x80, 0xFF, 0xFF, 0xFF, 0xFF});  // INT32_MIN, UINT32_MAX
  EXPECT_EQ(decode_sensor_value(n, 0, SensorValueType::integer32), -2147483648.0);
  EXPECT_EQ(decode_sensor_value(n, 4, SensorValueType::unsigned32), 4294967295.0);
  EXPECT_EQ(decode_sensor_value(n, 4, SensorValueType::integer32), -1.0);
  const auto bits = std::bit_cast<std::uint32_t>(-1.5f);  // 0xBFC00000
  CanFrame r = frame(0x194, {0, 0, 0, 0, 0, 0});
  for (int i = 0; i < 4; ++i)
    r.data[static_cast<std::size_t>(2 + i)] = static_cast<std::uint8_t>(bits >> (8 * i));
  EXPECT_EQ(decode_sensor_value(r, 2, SensorValueType::real32), -1.5);
  // A frame too short for the value.
  EXPECT_FALSE(decode_sensor_value(r, 4, SensorValueType::integer32).has_value());
  EXPECT_FALSE(decode_sensor_value(frame(0x194, {1}), 0, SensorValueType::integer16).has_value());
}

SensorConfig node_config() {
  SensorConfig s;
  s.name = "ft";
  s.kind = SensorKind::canopen;
  s.node_id = 20;
  s.heartbeat_consumer_ms = 60;
  s.values = {
      {"fz", 0x194, 0, SensorValueType::integer16, 0.01, 0, -300, 300, 0, 0},
      {"tz", 0x194, 2, SensorValueType::real32, 2, -1, -1e300, 1e300, 0, 0},
      {"range", 0x294, 0, SensorValueType::unsigned32, 1e-6, 0, 0, 2, 50, 0},
      {"raw", 0x294, 4, SensorValueType::unsigned16, 1, -1.5, -1e300, 1e300, 0, 0},
      {"i32", 0x394, 0, SensorValueType::integer32, 0.001, 10, -1e300, 1e300, 0, 0},
  };
  return s;
}

std::vector<MeasurementReading> sample(SensorNode& n, std::int64_t now) {
  std::vector<MeasurementReading> r(static_cast<std::size_t>(n.value_count()));
  n.sample(now, r);
  return r;
}

TEST(SensorNode, ScaleOffsetStampAndValidity) {
  SensorNode n(node_config(), CanopenConfig{});
  EXPECT_EQ(n.value_count(), 5);
  EXPECT_EQ(n.value_name(2), "range");
  auto r = sample(n, 0);
  for (const auto& x : r) EXPECT_FALSE(x.valid);  // nothing received yet
  const auto tz = std::bit_cast<std::uint32_t>(0.25f);
  EXPECT_TRUE(
      n.on_frame(frame(0x194, {0x38, 0xFF, static_cast<std::uint8_t>(tz), static_cast<std::uint8_t>(tz >> 8),
                               static_cast<std::uint8_t>(tz >> 16), static_cast<std::uint8_t>(tz >> 24)}),
                 5 * kMs));
  EXPECT_TRUE(n.on_frame(frame(0x294, {0x40, 0x42, 0x0F, 0x00, 0x03, 0x00}), 6 * kMs));  // 1e6 um, 3
  EXPECT_TRUE(n.on_frame(frame(0x394, {0x18, 0xFC, 0xFF, 0xFF}), 7 * kMs));              // -1000
  EXPECT_FALSE(n.on_frame(frame(0x195, {0, 0}), 7 * kMs));                               // not its frame
  r = sample(n, 8 * kMs);
  EXPECT_DOUBLE_EQ(r[0].value, -2.0);  // -200 * 0.01
  EXPECT_EQ(r[0].stamp_ns, 5 * kMs);   // the reception time
  EXPECT_DOUBLE_EQ(r[1].value, -0.5);  // 0.25 * 2 - 1
  EXPECT_DOUBLE_EQ(r[2].value, 1.0);   // 1e6 * 1e-6
  EXPECT_EQ(r[2].stamp_ns, 6 * kMs);
  EXPECT_DOUBLE_EQ(r[3].value, 1.5);  // 3 - 1.5
  EXPECT_DOUBLE_EQ(r[4].value, 9.0);  // -1000 * 0.001 + 10
  for (const auto& x : r) EXPECT_TRUE(x.valid);
  // Out of range (range > 2 m) is invalid, the other values of the frame are not affected.
  n.on_frame(frame(0x294, {0x80, 0x84, 0x1E, 0x00, 0x03, 0x00}), 9 * kMs);  // 2e6 um... 2.0 m: in range
  EXPECT_TRUE(sample(n, 9 * kMs)[2].valid);
  n.on_frame(frame(0x294, {0x81, 0x84, 0x1E, 0x00, 0x04, 0x00}), 10 * kMs);  // 2.000001 m
  r = sample(n, 10 * kMs);
  EXPECT_FALSE(r[2].valid);
  EXPECT_TRUE(r[3].valid);
  EXPECT_FALSE(n.faulted());  // on_out_of_range: invalid
  // REAL32 NaN and infinity are invalid.
  const auto nan = std::bit_cast<std::uint32_t>(std::numeric_limits<float>::quiet_NaN());
  n.on_frame(frame(0x194, {0, 0, static_cast<std::uint8_t>(nan), static_cast<std::uint8_t>(nan >> 8),
                           static_cast<std::uint8_t>(nan >> 16), static_cast<std::uint8_t>(nan >> 24)}),
             11 * kMs);
  r = sample(n, 11 * kMs);
  EXPECT_FALSE(r[1].valid);
  EXPECT_TRUE(r[0].valid);
  const auto inf = std::bit_cast<std::uint32_t>(std::numeric_limits<float>::infinity());
  n.on_frame(frame(0x194, {0, 0, static_cast<std::uint8_t>(inf), static_cast<std::uint8_t>(inf >> 8),
                           static_cast<std::uint8_t>(inf >> 16), static_cast<std::uint8_t>(inf >> 24)}),
             12 * kMs);
  EXPECT_FALSE(sample(n, 12 * kMs)[1].valid);
  // A short frame: its values invalid until a full one comes.
  n.on_frame(frame(0x394, {1, 2}), 13 * kMs);
  EXPECT_FALSE(sample(n, 13 * kMs)[4].valid);
}

TEST(SensorNode, AFrozenValueIsInvalidAfterFreezeMs) {
  SensorNode n(node_config(), CanopenConfig{});
  const auto send = [&](std::int64_t t, std::uint8_t low) {
    n.on_frame(frame(0x294, {low, 0, 0, 0, 3, 0}), t);
  };
  send(0, 10);
  for (std::int64_t t = 2; t <= 50; t += 2) {  // the same raw value on every frame for 50 ms: still valid
    send(t * kMs, 10);
    EXPECT_TRUE(sample(n, t * kMs)[2].valid) << t;
  }
  send(52 * kMs, 10);
  auto r = sample(n, 52 * kMs);
  EXPECT_FALSE(r[2].valid);  // stuck for 52 ms > freeze_ms 50
  EXPECT_TRUE(r[3].valid);   // no freeze check on it
  send(54 * kMs, 11);        // it moves again
  EXPECT_TRUE(sample(n, 54 * kMs)[2].valid);
}

TEST(SensorNode, OutOfRangeAsAFault) {
  SensorConfig c = node_config();
  c.on_out_of_range = SensorReaction::fault;
  SensorNode n(c, CanopenConfig{});
  n.start_supervision(0);
  n.on_frame(frame(0x194, {0x00, 0x80, 0, 0, 0, 0}), 1 * kMs);  // -32768 * 0.01 = -327.68 < -300
  EXPECT_FALSE(sample(n, 1 * kMs)[0].valid);
  EXPECT_TRUE(n.faulted());
  EXPECT_STREQ(n.fault_text(), "CANopen sensor node 20: value 'fz' = -327.68 outside [-300, 300]");
}

// ----- over the in-memory bus: the master, the backend, simulated drives and sensor node -----

std::string sensor_section(const char* on_loss) {
  return std::string(
             "sensors:\n  - name: ft\n    kind: canopen\n    node_id: 20\n    heartbeat_consumer_ms: 60\n") +
         "    on_loss: " + on_loss +
         "\n    values:\n"
         "      - {name: fz, cob_id: 0x194, byte: 0, type: INTEGER16, scale: 0.01, min: -300, max: 300}\n"
         "      - {name: tz, cob_id: 0x194, byte: 2, type: REAL32}\n"
         "      - {name: range, cob_id: 0x294, byte: 0, type: UNSIGNED32, scale: 1e-6, min: 0, max: 2}\n"
         "measurements:\n"
         "  a.force_z: {sensor: ft, value: fz, max_age_ms: 10}\n"
         "  a.torque_z: {sensor: ft, value: tz, max_age_ms: 10}\n"
         "  d.range: {sensor: ft, value: range, max_age_ms: 10}\n";
}

HalConfig cell(const char* on_loss) {
  const std::string path = std::string(TASC_SOURCE_DIR) + "/hal/config/socketcan.yaml";
  return parse_hal_config(read_config_file(path) + sensor_section(on_loss), "cell.yaml");
}

using DriveClock = DriveSetClock;

struct Cell {
  explicit Cell(const char* on_loss)
      : config(cell(on_loss)),
        net(2),
        devices(config, net.endpoint(1)),
        clock(devices),
        hw(config, net.endpoint(0), clock),
        period(static_cast<std::int64_t>(config.canopen.sync_period_s * 1e9)),
        v(config.drives.size(), 0.1) {
    devices.power_on(clock.now);
    node().set_value("fz", 12.34);
    node().set_value("tz", -0.75);
    node().set_value("range", 0.4);
  }
  SimulatedSensorNode& node() { return *devices.sensor_by_name("ft"); }
  void start() {
    std::string e;
    ASSERT_TRUE(hw.bind_measurements(config.measurement_bindings(), e)) << e;
    ASSERT_TRUE(hw.configure() && hw.activate()) << hw.fault().text();
  }
  /// One control cycle; false once the hardware reports a fault.
  bool cycle() {
    clock.sleep_ns(period);
    const bool ok = hw.read(clock.now);
    hw.write(clock.now, v);
    return ok;
  }
  bool all_valid() {
    bool ok = true;
    for (int i = 0; i < hw.measurement_count(); ++i) ok = ok && hw.measurement(i).valid;
    return ok;
  }
  bool none_valid() {
    bool any = false;
    for (int i = 0; i < hw.measurement_count(); ++i) any = any || hw.measurement(i).valid;
    return !any;
  }
  void expect_quick_stop_to_every_drive() {
    for (int i = 0; i < hw.drive_count(); ++i) EXPECT_EQ(hw.master().last_controlword(i), kCwQuickStop) << i;
  }
  HalConfig config;
  InMemoryCanNetwork net;
  SimulatedDriveSet devices;
  DriveClock clock;
  CanopenBackend hw;
  std::int64_t period;
  std::vector<double> v;
};

TEST(SensorNodeOnTheBus, ValuesReachTheHardwareByName) {
  Cell c("invalid");
  EXPECT_EQ(c.hw.source_count(), 1);  // the backend's own source: the configuration's node
  c.start();
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(c.cycle()) << c.hw.fault().text();
  EXPECT_EQ(c.node().nmt(), NmtState::operational);  // started with the drives
  ASSERT_EQ(c.hw.measurement_count(), 3);
  const int fz = c.hw.measurement_index("a.force_z"), tz = c.hw.measurement_index("a.torque_z"),
            range = c.hw.measurement_index("d.range");
  EXPECT_DOUBLE_EQ(c.hw.measurement(fz).value, 12.34);  // raw 1234 * 0.01
  EXPECT_DOUBLE_EQ(c.hw.measurement(tz).value, -0.75);
  EXPECT_NEAR(c.hw.measurement(range).value, 0.4, 1e-6);
  EXPECT_TRUE(c.all_valid());
  // Stamped when the master read the frame: the node answers the SYNC of the last write
  // within this cycle, so the stamp is this read's now.
  EXPECT_EQ(c.hw.measurement(fz).stamp_ns, c.clock.now);
  EXPECT_EQ(c.hw.measurement_age_ns(fz), 0);
  c.node().set_value("fz", -5.0);
  ASSERT_TRUE(c.cycle());
  ASSERT_TRUE(c.cycle());
  EXPECT_DOUBLE_EQ(c.hw.measurement(fz).value, -5.0);
}

// A node that stops sending its TPDOs (heartbeat still alive) goes invalid once its readings
// are older than max_age_ms (10 ms = 5 cycles at 2 ms), and is valid again with the first
// fresh frame.
TEST(SensorNodeOnTheBus, ASilentNodeGoesInvalidWithinItsMaxAgeAndComesBack) {
  Cell c("invalid");
  c.start();
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(c.cycle());
  ASSERT_TRUE(c.all_valid());
  c.node().stop_tpdos(true);
  const std::int64_t silent_from = c.clock.now;
  int valid_cycles = 0;
  while (c.cycle() && c.hw.measurement(0).valid) ++valid_cycles;
  EXPECT_EQ(c.hw.state(), LifecycleState::active);  // invalid, not a fault
  EXPECT_TRUE(c.none_valid());
  EXPECT_GT(c.clock.now - silent_from, 10 * kMs);             // not before its max age
  EXPECT_LE(c.clock.now - silent_from, 10 * kMs + c.period);  // and within one cycle after it
  EXPECT_GE(valid_cycles, 4);
  c.node().stop_tpdos(false);
  ASSERT_TRUE(c.cycle());
  EXPECT_TRUE(c.all_valid());
}

TEST(SensorNodeOnTheBus, HeartbeatLossMakesItsValuesInvalidAndTheyComeBack) {
  Cell c("invalid");
  c.start();
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(c.cycle());
  c.devices.command("heartbeat-stop 20", c.clock.now);
  const std::int64_t t = c.clock.now;
  while (c.cycle() && c.all_valid() && c.clock.now - t < 200 * kMs) {
  }
  EXPECT_EQ(c.hw.state(), LifecycleState::active);
  EXPECT_TRUE(c.none_valid());  // TPDOs still arrive, but a node without heartbeat is not trusted
  EXPECT_STREQ(c.hw.master().sensor(0).loss_text(), "heartbeat lost (none for 60 ms)");
  // Detected after the consumer time since the last heartbeat (sent at most 20 ms before t).
  EXPECT_GT(c.clock.now - t, (60 - 20) * kMs);
  EXPECT_LE(c.clock.now - t, 60 * kMs + c.period);
  c.devices.command("clear 20", c.clock.now);
  for (int k = 0; k < 15; ++k) ASSERT_TRUE(c.cycle());  // the next heartbeat within 20 ms
  EXPECT_TRUE(c.all_valid());
}

TEST(SensorNodeOnTheBus, HeartbeatLossAsAFaultStopsEveryDriveInThatCycle) {
  Cell c("fault");
  c.start();
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(c.cycle());
  c.devices.command("heartbeat-stop 20", c.clock.now);
  const std::int64_t t = c.clock.now;
  while (c.cycle() && c.clock.now - t < 200 * kMs) {
  }
  EXPECT_EQ(c.hw.state(), LifecycleState::error);
  EXPECT_EQ(c.hw.fault().text(), "sensor 'ft': CANopen sensor node 20: heartbeat lost (none for 60 ms)");
  EXPECT_LE(c.clock.now - t, 60 * kMs + c.period);
  c.expect_quick_stop_to_every_drive();  // the write of the cycle that saw it
  c.clock.sleep_ns(c.period);            // the drives took it at the SYNC
  for (int i = 0; i < c.devices.size(); ++i)
    EXPECT_NE(c.devices.drive(i).state(), Cia402State::operation_enabled) << i;
}

// A node that reboots (boot-up heartbeat after the start) has lost its operational state:
// its values are invalid (on_loss: invalid), or it is a fault.
TEST(SensorNodeOnTheBus, ARebootedNodeIsLost) {
  for (const char* reaction : {"invalid", "fault"}) {
    Cell c(reaction);
    c.start();
    for (int k = 0; k < 5; ++k) ASSERT_TRUE(c.cycle());
    c.node().power_on(c.clock.now, c.net.endpoint(1));
    const bool ok = c.cycle();
    EXPECT_STREQ(c.hw.master().sensor(0).loss_text(), "NMT state 0x00 (not operational)") << reaction;
    if (std::string(reaction) == "invalid") {
      EXPECT_TRUE(ok);
      EXPECT_TRUE(c.none_valid());
    } else {
      EXPECT_FALSE(ok);
      EXPECT_EQ(c.hw.fault().text(), "sensor 'ft': CANopen sensor node 20: NMT state 0x00 (not operational)");
      c.expect_quick_stop_to_every_drive();
    }
  }
}

TEST(SensorNodeOnTheBus, EmcyMakesItsValuesInvalidUntilTheErrorReset) {
  Cell c("invalid");
  c.start();
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(c.cycle());
  c.devices.command("fault 20 0x5000", c.clock.now);
  ASSERT_TRUE(c.cycle());
  EXPECT_TRUE(c.none_valid());
  EXPECT_STREQ(c.hw.master().sensor(0).loss_text(), "EMCY 0x5000, error register 0x01");
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(c.cycle());
  EXPECT_TRUE(c.none_valid());
  c.node().emcy(0, 0, c.net.endpoint(1));  // error reset
  ASSERT_TRUE(c.cycle());
  EXPECT_TRUE(c.all_valid());
}

TEST(SensorNodeOnTheBus, EmcyAsAFaultStopsEveryDriveInThatCycle) {
  Cell c("fault");
  c.start();
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(c.cycle());
  c.devices.command("fault 20 0x5000", c.clock.now);
  EXPECT_FALSE(c.cycle());
  EXPECT_EQ(c.hw.fault().text(), "sensor 'ft': CANopen sensor node 20: EMCY 0x5000, error register 0x01");
  c.expect_quick_stop_to_every_drive();
}

TEST(SensorNodeOnTheBus, OutOfRangeFrozenAndNanInjections) {
  Cell c("invalid");
  c.start();
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(c.cycle());
  const int fz = c.hw.measurement_index("a.force_z"), tz = c.hw.measurement_index("a.torque_z"),
            range = c.hw.measurement_index("d.range");
  ASSERT_EQ(c.devices.command("value 20 range 2.5", c.clock.now), "");
  ASSERT_TRUE(c.cycle());
  ASSERT_TRUE(c.cycle());
  EXPECT_FALSE(c.hw.measurement(range).valid);
  EXPECT_NEAR(c.hw.measurement(range).value, 2.5, 1e-6);
  EXPECT_TRUE(c.hw.measurement(fz).valid);
  c.node().override_value(1, std::nan(""));
  ASSERT_TRUE(c.cycle());
  ASSERT_TRUE(c.cycle());
  EXPECT_FALSE(c.hw.measurement(tz).valid);  // REAL32 NaN
  c.devices.command("clear 20", c.clock.now);
  ASSERT_TRUE(c.cycle());
  ASSERT_TRUE(c.cycle());
  EXPECT_TRUE(c.all_valid());
  EXPECT_NE(c.devices.command("value 20 nothing 1", c.clock.now), "");
}

// The shipped RoSta configuration: the F/T sensor and the laser over CAN reach the task's
// measurement names (the camera is the DDS input's, bound where that source exists).
TEST(SensorNodeOnTheBus, TheRostaConfigurationsCanMeasurements) {
  const HalConfig config = load_hal_config(std::string(TASC_SOURCE_DIR) + "/hal/config/rosta-sensors.yaml");
  ASSERT_EQ(config.measurements.size(), 8u);
  InMemoryCanNetwork net(2);
  SimulatedDriveSet devices(config, net.endpoint(1));
  ASSERT_EQ(devices.sensor_count(), 2);
  DriveSetClock clock(devices);
  CanopenBackend hw(config, net.endpoint(0), clock);
  devices.power_on(clock.now);
  devices.sensor_by_name("ft")->set_provider([](std::int64_t, std::span<double> v) {
    v[0] = -20.0;  // fz, N
    v[1] = 0.125;  // tx, N m
    v[2] = -0.25;  // ty
  });
  devices.sensor_by_name("laser")->set_value("range", 0.2);
  std::vector<MeasurementBinding> can;
  for (const auto& b : config.measurement_bindings())
    if (b.sensor != "camera") can.push_back(b);
  std::string e;
  ASSERT_TRUE(hw.bind_measurements(can, e)) << e;
  ASSERT_TRUE(hw.configure() && hw.activate()) << hw.fault().text();
  const std::vector<double> v(config.drives.size(), 0.0);
  const auto period = static_cast<std::int64_t>(config.canopen.sync_period_s * 1e9);
  for (int k = 0; k < 10; ++k) {
    clock.sleep_ns(period);
    ASSERT_TRUE(hw.read(clock.now)) << hw.fault().text();
    ASSERT_TRUE(hw.write(clock.now, v));
  }
  const auto m = [&](const char* name) { return hw.measurement(hw.measurement_index(name)); };
  EXPECT_DOUBLE_EQ(m("a.force_z").value, -20.0);
  EXPECT_DOUBLE_EQ(m("a.torque_x").value, 0.125);
  EXPECT_DOUBLE_EQ(m("a.torque_y").value, -0.25);
  EXPECT_NEAR(m("d.range").value, 0.2, 1e-6);
  for (int i = 0; i < hw.measurement_count(); ++i)
    EXPECT_TRUE(hw.measurement(i).valid) << hw.measurement_name(i);
  // Without the camera source the full binding names what is missing.
  CanopenBackend hw2(config, net.endpoint(0), clock);
  EXPECT_FALSE(hw2.bind_measurements(config.measurement_bindings(), e));
  EXPECT_NE(e.find("rosta-sensors.yaml:60:3: error: field 'measurements.b.u.sensor': unknown sensor 'camera' "
                   "(known: ft, laser)"),
            std::string::npos)
      << e;
}

TEST(SensorNodeOnTheBus, ReadDoesNotAllocate) {
  Cell c("invalid");
  c.start();
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(c.cycle());
  bool ok = true;
  tasc::realtime::AllocationCounts n;
  for (int k = 0; k < 50; ++k) {
    c.clock.sleep_ns(c.period);  // the simulated devices allocate; the hardware must not
    tasc::realtime::AllocationGuard guard;
    ok = c.hw.read(c.clock.now) && c.hw.write(c.clock.now, c.v) && ok;
    const auto counts = guard.counts();
    n.allocations += counts.allocations;
  }
  EXPECT_TRUE(ok);
  EXPECT_TRUE(c.all_valid());
  EXPECT_EQ(n.allocations, 0);
}

}  // namespace
