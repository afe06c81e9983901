// The hardware configuration: the shipped examples parse, unit conversion, and every
// error names file:line:column, the field and the value.
#include "hal/master_bring_up.hpp"

#include <gtest/gtest.h>
#include <tasc/hal/hal_config.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

namespace {
using namespace tasc::hal;

std::string error_of(const std::string& text) {
  return tasc::hal::test::config_error_of(text, "robot.yaml");
}

const std::string head = "backend: socketcan\ndrives:\n";

TEST(HalConfig, ShippedExamplesParse) {
  const HalConfig c = load_hal_config(std::string(TASC_SOURCE_DIR) + "/hal/config/socketcan.yaml");
  EXPECT_EQ(c.backend, BackendKind::socketcan);
  ASSERT_EQ(c.drives.size(), 8u);
  EXPECT_EQ(c.joint_count(), 6);
  EXPECT_EQ(c.wheel_count(), 2);
  EXPECT_EQ(c.canopen.interface, "vcan0");
  EXPECT_DOUBLE_EQ(c.canopen.sync_period_s, 0.002);
  EXPECT_EQ(c.canopen.sync_cob_id, 0x80u);
  EXPECT_EQ(c.drives[3].gear_ratio, 50);   // its own value
  EXPECT_EQ(c.drives[0].gear_ratio, 100);  // drive_defaults
  EXPECT_EQ(c.drives[6].max_velocity, 5.0);
  EXPECT_EQ(c.drives[2].rpdo1_cob_id, 0x203u);
  EXPECT_EQ(c.drives[2].tpdo1_cob_id, 0x183u);
  EXPECT_EQ(c.drives[2].tpdo2_cob_id, 0x283u);
  const HalConfig s = load_hal_config(std::string(TASC_SOURCE_DIR) + "/hal/config/sim.yaml");
  EXPECT_EQ(s.backend, BackendKind::sim);
  EXPECT_EQ(s.drives.size(), 8u);
}

TEST(HalConfig, CountsPerRadian) {
  DriveConfig d;
  d.encoder_counts = 4096;
  d.gear_ratio = 100;
  EXPECT_NEAR(d.counts_per_rad(), 409600 / (2 * M_PI), 1e-9);
  EXPECT_NEAR(2 * M_PI * d.counts_per_rad(), 409600, 1e-6);  // one output turn
}

TEST(HalConfig, CustomCobIds) {
  const HalConfig c = parse_hal_config(
      head + "  - {node_id: 3, rpdo1_cob_id: 0x310, tpdo1_cob_id: 0x290, coordinate: j1}\n", "x");
  EXPECT_EQ(c.drives[0].rpdo1_cob_id, 0x310u);
  EXPECT_EQ(c.drives[0].tpdo1_cob_id, 0x290u);
  EXPECT_EQ(c.drives[0].name, "drive3");
}

TEST(HalConfig, ErrorsNameFileLineFieldAndValue) {
  EXPECT_EQ(error_of(head + "  - {node_id: 300, coordinate: j2}\n"),
            "robot.yaml:3:15: error: field 'drives[0].node_id': out of range 1..127 (value '300')");
  EXPECT_EQ(error_of("backend: can\ndrives: []\n"),
            "robot.yaml:1:10: error: field 'backend': expected 'sim' or 'socketcan' (value 'can')");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, coordinate: j3}\n  - {node_id: 1, coordinate: j4}\n"),
            "robot.yaml:4:15: error: field 'drives[1].node_id': duplicate node id (value '1')");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, gear_ratio: -2, coordinate: j5}\n"),
            "robot.yaml:3:30: error: field 'drives[0].gear_ratio': out of range (0, 1e+06] (value '-2')");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, encoder_counts: lots, coordinate: j6}\n"),
            "robot.yaml:3:34: error: field 'drives[0].encoder_counts': not an integer (value 'lots')");
  const std::string unknown =
      error_of("backend: sim\ncanopen:\n  sync_period: 2\ndrives:\n  - {node_id: 1, coordinate: j7}\n");
  EXPECT_NE(unknown.find("robot.yaml:3:3: error: field 'canopen.sync_period': unknown field"),
            std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("sync_period_ms"), std::string::npos);  // the known fields are listed
  EXPECT_NE(error_of("backend: sim\ncanopen:\n  heartbeat_producer_ms: 100\n  heartbeat_consumer_ms: "
                     "50\ndrives:\n  - {node_id: 1, coordinate: j8}\n")
                .find("robot.yaml:4:26: error: field 'canopen.heartbeat_consumer_ms': must exceed "
                      "heartbeat_producer_ms"),
            std::string::npos);
  EXPECT_NE(
      error_of("backend: sim\ncanopen:\n  sync_period_ms: 0\ndrives:\n  - {node_id: 1, coordinate: j9}\n")
          .find("robot.yaml:3:19: error: field 'canopen.sync_period_ms'"),
      std::string::npos);
  EXPECT_NE(error_of(head + "  - {node_id: 1, wheel: left}\n").find("exactly 2 wheels"), std::string::npos);
  EXPECT_NE(error_of(head + "  - {name: a, node_id: 1, coordinate: arm.q1}\n").find("no error"),
            std::string::npos);
  EXPECT_NE(error_of("backend: sim\n").find("robot.yaml:1:1: error: field 'drives': missing"),
            std::string::npos);
  EXPECT_NE(
      error_of(
          head +
          "  - {node_id: 1, encoder_counts: 1048576, gear_ratio: 1000, max_velocity: 100, coordinate: j11}\n")
          .find("field 'drives[0].max_velocity': exceeds the 32-bit target velocity"),
      std::string::npos);
  EXPECT_NE(error_of("backend: [sim\n").find("robot.yaml:"),
            std::string::npos);  // YAML syntax, with a position
  EXPECT_NE(error_of(head + "  - {node_id: 1, rpdo1_cob_id: 0x181, coordinate: j12}\n  - {node_id: 2, "
                            "tpdo1_cob_id: 0x181, coordinate: j13}\n")
                .find("COB-ID 0x181 used twice"),
            std::string::npos);
}

TEST(HalConfig, NonScalarKeysAreErrorsAtTheirPosition) {
  // Was yaml-cpp's "bad conversion" without file or field, escaping as a YAML::Exception.
  EXPECT_EQ(error_of("backend: sim\n[a, b]: 1\ndrives:\n  - {node_id: 1, coordinate: j14}\n"),
            "robot.yaml:2:1: error: a key is a list, expected a name");
  EXPECT_EQ(error_of("backend: sim\ncart:\n  {track: 1}: 2\ndrives:\n  - {node_id: 1, coordinate: j15}\n"),
            "robot.yaml:3:3: error: a key in field 'cart' is a mapping, expected a name");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, [2]: 3, coordinate: j16}\n"),
            "robot.yaml:3:18: error: a key in field 'drives[0]' is a list, expected a name");
  EXPECT_EQ(error_of("backend: sim\ndrive_defaults:\n  ? [gear_ratio]\n  : 2\ndrives:\n  - {node_id: 1, "
                     "coordinate: j17}\n"),
            "robot.yaml:3:5: error: a key in field 'drive_defaults' is a list, expected a name");
  EXPECT_EQ(error_of("backend: sim\n~: 1\ndrives:\n  - {node_id: 1, coordinate: j18}\n"),
            "robot.yaml:2:1: error: a key is empty, expected a name");
}

TEST(HalConfig, AFieldGivenTwiceIsAnError) {
  EXPECT_EQ(error_of("backend: sim\nbackend: socketcan\ndrives:\n  - {node_id: 1, coordinate: j19}\n"),
            "robot.yaml:2:1: error: field 'backend': given twice (value 'backend')");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, node_id: 2, coordinate: j20}\n"),
            "robot.yaml:3:18: error: field 'drives[0].node_id': given twice (value 'node_id')");
}

// The master sends its heartbeat with a SYNC: a period that is not a multiple of the SYNC
// period would come every 40 or 60 ms for 50 ms (issue 11), so it is an error; the consumer
// times written to the drives (0x1016) and the master's own watch must leave one SYNC
// period of jitter above the produced period.
TEST(HalConfig, HeartbeatTimingMustFitTheSyncPeriod) {
  const auto canopen = [](const std::string& fields) {
    return error_of("backend: socketcan\ncanopen:\n  sync_period_ms: 20\n" + fields +
                    "drives:\n  - {node_id: 1, coordinate: j21}\n");
  };
  EXPECT_EQ(
      canopen("  master_heartbeat_ms: 50\n  drive_consumer_ms: 1000\n"),
      "robot.yaml:4:24: error: field 'canopen.master_heartbeat_ms': 50 ms is not a multiple of "
      "sync_period_ms (20 ms): the heartbeat goes out with a SYNC, so it would come every 60 or 40 ms; use "
      "a multiple, e.g. 60 (value '50')");
  EXPECT_EQ(
      canopen("  master_heartbeat_ms: 10\n  drive_consumer_ms: 1000\n"),
      "robot.yaml:4:24: error: field 'canopen.master_heartbeat_ms': 10 ms is shorter than sync_period_ms "
      "(20 ms): the heartbeat goes out with a SYNC; use a multiple of it (value '10')");
  EXPECT_EQ(canopen("  master_heartbeat_ms: 40\n  drive_consumer_ms: 60\n"),
            "robot.yaml:5:22: error: field 'canopen.drive_consumer_ms': must exceed master_heartbeat_ms (40) "
            "plus one SYNC period (20 ms) of jitter, or be 0 (value '60')");
  EXPECT_EQ(
      canopen("  heartbeat_producer_ms: 50\n  heartbeat_consumer_ms: 70\n  master_heartbeat_ms: 40\n"),
      "robot.yaml:5:26: error: field 'canopen.heartbeat_consumer_ms': must exceed heartbeat_producer_ms "
      "(50) plus one SYNC period (20 ms) of jitter (value '70')");
  const HalConfig ok = parse_hal_config(
      "backend: socketcan\ncanopen:\n  sync_period_ms: 20\n  master_heartbeat_ms: 60\n  drive_consumer_ms: "
      "81\n"
      "  heartbeat_producer_ms: 50\n  heartbeat_consumer_ms: 71\ndrives:\n  - {node_id: 1, coordinate: "
      "j22}\n",
      "robot.yaml");
  EXPECT_EQ(ok.canopen.master_heartbeat_ms, 60);
  EXPECT_EQ(ok.canopen.on_exit_nmt, ExitNmt::pre_operational);  // the default
}

TEST(HalConfig, OnExitNmtAndStopTimeout) {
  const auto with = [](const std::string& fields) {
    return parse_hal_config(
        "backend: socketcan\ncanopen:\n" + fields + "drives:\n  - {node_id: 1, coordinate: j23}\n",
        "robot.yaml");
  };
  EXPECT_EQ(with("  on_exit_nmt: stopped\n").canopen.on_exit_nmt, ExitNmt::stopped);
  EXPECT_EQ(with("  on_exit_nmt: reset_communication\n").canopen.on_exit_nmt, ExitNmt::reset_communication);
  EXPECT_EQ(with("  stop_timeout_ms: 250\n").canopen.stop_timeout_ms, 250);
  EXPECT_EQ(error_of("backend: socketcan\ncanopen:\n  on_exit_nmt: operational\ndrives:\n  - {node_id: 1, "
                     "coordinate: j24}\n"),
            "robot.yaml:3:16: error: field 'canopen.on_exit_nmt': expected 'pre_operational', 'stopped' or "
            "'reset_communication' (value 'operational')");
  EXPECT_EQ(
      error_of(
          "backend: socketcan\ncanopen:\n  stop_timeout_ms: 0\ndrives:\n  - {node_id: 1, coordinate: j25}\n"),
      "robot.yaml:3:20: error: field 'canopen.stop_timeout_ms': out of range 1..65535 (value '0')");
}

// Drives are bound to the task by name: a joint names its task coordinate, a wheel its side;
// the backends' order is the joints as in the file, then left, right.
TEST(HalConfig, DrivesNameTheirCoordinateOrWheel) {
  const HalConfig c = parse_hal_config(head +
                                           "  - {name: r, node_id: 4, wheel: right}\n"
                                           "  - {name: b, node_id: 2, coordinate: arm.q2}\n"
                                           "  - {name: l, node_id: 3, wheel: left}\n"
                                           "  - {name: a, node_id: 1, coordinate: arm.q1}\n",
                                       "robot.yaml");
  ASSERT_EQ(c.drives.size(), 4u);
  EXPECT_EQ(c.drives[0].name, "b");
  EXPECT_EQ(c.drives[1].name, "a");
  EXPECT_EQ(c.drives[2].wheel, WheelSide::left);
  EXPECT_EQ(c.drives[3].wheel, WheelSide::right);
  EXPECT_EQ(c.drives[3].line, 3);             // its line in the file
  EXPECT_EQ(c.drives[3].field, "drives[0]");  // its index in the file, for errors
  EXPECT_EQ(c.error_prefix(c.drives[3].field), "robot.yaml:3:1: error: field 'drives[0]': ");
  EXPECT_EQ(c.drive_of_coordinate("arm.q1"), 1);
  EXPECT_EQ(c.drive_of_coordinate("arm.q3"), -1);
  EXPECT_EQ(c.error_prefix("drives[2]"), "robot.yaml:5:1: error: field 'drives[2]': ");
  const HalConfig rosta = load_hal_config(std::string(TASC_SOURCE_DIR) + "/hal/config/sim.yaml");
  EXPECT_EQ(rosta.drives[2].coordinate, "arm.q3");

  EXPECT_EQ(
      error_of(head + "  - {node_id: 1}\n"),
      "robot.yaml:3:5: error: field 'drives[0].coordinate': missing: the task coordinate this joint drives "
      "(e.g. arm.q3), or 'wheel: left|right'");
  EXPECT_EQ(
      error_of(head + "  - {node_id: 1, coordinate: arm.q1}\n  - {node_id: 2, coordinate: arm.q1}\n"),
      "robot.yaml:4:30: error: field 'drives[1].coordinate': coordinate 'arm.q1' is driven twice (drive "
      "'drive1', line 3) (value 'arm.q1')");
  EXPECT_EQ(
      error_of(head + "  - {node_id: 1, wheel: left}\n  - {node_id: 2, wheel: left}\n"),
      "robot.yaml:4:25: error: field 'drives[1].wheel': two left wheels (drive 'drive1', line 3) (value "
      "'left')");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, wheel: middle}\n"),
            "robot.yaml:3:25: error: field 'drives[0].wheel': expected 'left' or 'right' (value 'middle')");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, wheel: left, coordinate: arm.q1}\n"),
            "robot.yaml:3:25: error: field 'drives[0].wheel': a drive has either 'coordinate' (a joint) or "
            "'wheel', not both (value 'left')");
  EXPECT_NE(error_of(head + "  - {node_id: 1, kind: joint, coordinate: arm.q1}\n")
                .find("robot.yaml:3:24: error: field 'drives[0].kind': replaced by 'coordinate:"),
            std::string::npos);
  EXPECT_EQ(error_of(head + "  - {node_id: 1, coordinate: [a]}\n"),
            "robot.yaml:3:30: error: field 'drives[0].coordinate': expected a non-empty string");
  EXPECT_EQ(
      error_of(head + "  - {node_id: 1, coordinate: 'arm q1'}\n"),
      "robot.yaml:3:30: error: field 'drives[0].coordinate': not a name (letters, digits, '_', '.', '-', "
      "'[', ']') (value 'arm q1')");
}

const std::string can_head =
    "backend: socketcan\ndrives:\n  - {node_id: 1, coordinate: arm.q1}\nsensors:\n"
    "  - name: ft\n    kind: canopen\n    node_id: 20\n    heartbeat_consumer_ms: 100\n    on_loss: fault\n"
    "    values:\n";
// can_head is 10 lines; the values start at line 11.

TEST(HalConfig, SensorsAndMeasurements) {
  const HalConfig c =
      parse_hal_config(can_head +
                           "      - {name: fz, cob_id: 0x194, byte: 0, type: INTEGER16, scale: 0.01, offset: "
                           "-1, min: -100, max: 100}\n"
                           "      - {name: tx, cob_id: 0x194, byte: 2, type: REAL32, freeze_ms: 50}\n"
                           "  - {name: cam, kind: dds, topic: features, values: [u0, v0]}\n"
                           "  - {name: world, kind: sim}\n"
                           "measurements:\n"
                           "  a.force_z: {sensor: ft, value: fz, max_age_ms: 10}\n"
                           "  b.u: {sensor: cam, value: u0}\n"
                           "  d.range: {sensor: world, value: anything, max_age_ms: 2.5}\n",
                       "robot.yaml");
  ASSERT_EQ(c.sensors.size(), 3u);
  const SensorConfig& ft = c.sensors[0];
  EXPECT_EQ(ft.kind, SensorKind::canopen);
  EXPECT_EQ(ft.node_id, 20);
  EXPECT_EQ(ft.heartbeat_consumer_ms, 100);
  EXPECT_EQ(ft.on_loss, SensorReaction::fault);
  EXPECT_EQ(ft.on_out_of_range, SensorReaction::invalid);
  ASSERT_EQ(ft.values.size(), 2u);
  EXPECT_EQ(ft.values[0].cob_id, 0x194u);
  EXPECT_EQ(ft.values[0].type, SensorValueType::integer16);
  EXPECT_DOUBLE_EQ(ft.values[0].scale, 0.01);
  EXPECT_DOUBLE_EQ(ft.values[0].offset, -1);
  EXPECT_DOUBLE_EQ(ft.values[0].max, 100);
  EXPECT_EQ(ft.values[1].byte, 2);
  EXPECT_DOUBLE_EQ(ft.values[1].freeze_ms, 50);
  EXPECT_EQ(c.sensors[1].topic, "features");
  EXPECT_EQ(c.sensors[1].value_names, (std::vector<std::string>{"u0", "v0"}));
  const auto b = c.measurement_bindings();
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[0].measurement, "a.force_z");
  EXPECT_EQ(b[0].sensor, "ft");
  EXPECT_EQ(b[0].value, "fz");
  EXPECT_EQ(b[0].max_age_ns, 10'000'000);
  EXPECT_EQ(b[0].where, "robot.yaml:16:3");
  EXPECT_EQ(b[0].field, "measurements.a.force_z");
  EXPECT_EQ(b[1].max_age_ns, 0);  // no limit
  EXPECT_EQ(b[2].max_age_ns, 2'500'000);
  EXPECT_EQ(c.error_prefix("measurements.b.u"), "robot.yaml:17:1: error: field 'measurements.b.u': ");
}

TEST(HalConfig, SensorErrorsNameFileLineField) {
  const std::string v = "      - {name: fz, cob_id: 0x194, byte: 0, type: INTEGER16}\n";
  const auto with = [&](const std::string& rest) { return error_of(can_head + v + rest); };
  // The values of a CANopen node.
  EXPECT_EQ(
      error_of(can_head + "      - {name: fz, cob_id: 0x194, byte: 0, type: INT16}\n"),
      "robot.yaml:11:50: error: field 'sensors[0].values[0].type': expected one of 'INTEGER16', 'INTEGER32', "
      "'UNSIGNED16', 'UNSIGNED32', 'REAL32' (value 'INT16')");
  EXPECT_EQ(error_of(can_head + "      - {name: fz, cob_id: 0x194, byte: 6, type: INTEGER32}\n"),
            "robot.yaml:11:41: error: field 'sensors[0].values[0].byte': a INTEGER32 at byte 6 does not fit "
            "in the 8 "
            "bytes of a frame (value '6')");
  EXPECT_EQ(error_of(can_head + "      - {name: fz, byte: 0, type: INTEGER16}\n"),
            "robot.yaml:11:9: error: field 'sensors[0].values[0].cob_id': missing");
  EXPECT_EQ(
      error_of(can_head + "      - {name: fz, cob_id: 0x194, byte: 0, type: INTEGER16, gain: 2}\n"),
      "robot.yaml:11:61: error: field 'sensors[0].values[0].gain': unknown field (known: name, cob_id, byte, "
      "type, scale, offset, min, max, freeze_ms) (value 'gain')");
  EXPECT_EQ(error_of(can_head + "      - {name: fz, cob_id: 0x194, byte: 0, type: INTEGER16, scale: x}\n"),
            "robot.yaml:11:68: error: field 'sensors[0].values[0].scale': not a finite number (value 'x')");
  EXPECT_EQ(
      with("      - {name: fz, cob_id: 0x195, byte: 0, type: INTEGER16}\n"),
      "robot.yaml:12:16: error: field 'sensors[0].values[1].name': duplicate value name 'fz' (value 'fz')");
  EXPECT_EQ(with("      - {name: fy, cob_id: 0x194, byte: 1, type: INTEGER16}\n"),
            "robot.yaml:12:41: error: field 'sensors[0].values[1].byte': overlaps value 'fz' in COB-ID 0x194 "
            "(bytes "
            "0..1) (value '1')");
  EXPECT_EQ(with("      - {name: fy, cob_id: 0x194, byte: 2, type: INTEGER16, min: 5, max: 1}\n"),
            "robot.yaml:12:74: error: field 'sensors[0].values[1].max': must exceed min (value '1')");
  // COB-IDs and node ids that collide with a drive's, the master's or another node's.
  EXPECT_EQ(
      error_of(can_head + "      - {name: fz, cob_id: 0x181, byte: 0, type: INTEGER16}\n"),
      "robot.yaml:11:28: error: field 'sensors[0].values[0].cob_id': COB-ID 0x181 is used by drive 'drive1' "
      "TPDO1 (value '0x181')");
  EXPECT_EQ(
      error_of(can_head + "      - {name: fz, cob_id: 0x201, byte: 0, type: INTEGER16}\n"),
      "robot.yaml:11:28: error: field 'sensors[0].values[0].cob_id': COB-ID 0x201 is used by drive 'drive1' "
      "RPDO1 (value '0x201')");
  EXPECT_EQ(
      with("  - {name: laser, kind: canopen, node_id: 21, values: [{name: r, cob_id: 0x194, byte: 4, type: "
           "UNSIGNED32}]}\n"),
      "robot.yaml:12:74: error: field 'sensors[1].values[0].cob_id': COB-ID 0x194 is used by sensor 'ft' "
      "(value '0x194')");
  EXPECT_EQ(
      with("  - {name: laser, kind: canopen, node_id: 20, values: [{name: r, cob_id: 0x195, byte: 0, type: "
           "UNSIGNED32}]}\n"),
      "robot.yaml:12:43: error: field 'sensors[1].node_id': its EMCY COB-ID 0x94 is sensor 'ft' EMCY's "
      "(value "
      "'20')");
  EXPECT_EQ(
      error_of("backend: socketcan\ndrives:\n  - {node_id: 20, coordinate: arm.q1}\nsensors:\n"
               "  - {name: ft, kind: canopen, node_id: 20, values: [{name: r, cob_id: 0x195, byte: 0, type: "
               "UNSIGNED32}]}\n"),
      "robot.yaml:5:40: error: field 'sensors[0].node_id': the node id of drive 'drive20' (value '20')");
  // The sensors themselves.
  EXPECT_EQ(with("  - {name: ft, kind: sim}\n"),
            "robot.yaml:12:12: error: field 'sensors[1].name': duplicate sensor name 'ft' (value 'ft')");
  EXPECT_EQ(with("  - {name: x, kind: udp}\n"),
            "robot.yaml:12:21: error: field 'sensors[1].kind': expected one of 'canopen', 'dds', 'sim' "
            "(value 'udp')");
  EXPECT_EQ(with("  - {name: x, kind: dds}\n"), "robot.yaml:12:5: error: field 'sensors[1].topic': missing");
  EXPECT_EQ(
      with("  - {name: x, kind: sim, topic: t}\n"),
      "robot.yaml:12:26: error: field 'sensors[1].topic': unknown field (known: name, kind, values) (value "
      "'topic')");
  EXPECT_EQ(with("  - {name: x, kind: dds, topic: t, values: [a, a]}\n"),
            "robot.yaml:12:48: error: field 'sensors[1].values[1]': duplicate value name 'a' (value 'a')");
  EXPECT_EQ(error_of("backend: sim\ndrives:\n  - {node_id: 1, coordinate: arm.q1}\nsensors:\n"
                     "  - {name: ft, kind: canopen, node_id: 20, values: []}\n"),
            "robot.yaml:5:22: error: field 'sensors[0].kind': a CANopen sensor node needs 'backend: "
            "socketcan' (value "
            "'canopen')");
  EXPECT_EQ(with("  - name: x\n    kind: canopen\n    node_id: 22\n    on_loss: ignore\n    values: []\n"),
            "robot.yaml:15:14: error: field 'sensors[1].on_loss': expected one of 'invalid', 'fault' (value "
            "'ignore')");
  // Measurements: unknown sensor or value (the known ones listed), twice, bad fields.
  EXPECT_EQ(with("measurements:\n  a.force_z: {sensor: fts, value: fz}\n"),
            "robot.yaml:13:23: error: field 'measurements.a.force_z.sensor': unknown sensor 'fts' (known: "
            "ft) (value "
            "'fts')");
  EXPECT_EQ(
      with("measurements:\n  a.force_z: {sensor: ft, value: fx}\n"),
      "robot.yaml:13:34: error: field 'measurements.a.force_z.value': sensor 'ft' has no value 'fx' (its "
      "values: fz) (value 'fx')");
  EXPECT_EQ(
      with("measurements:\n  a.force_z: {sensor: ft, value: fz}\n  a.force_z: {sensor: ft, value: fz}\n"),
      "robot.yaml:14:3: error: field 'measurements.a.force_z': measurement bound twice (first at line 13) "
      "(value "
      "'a.force_z')");
  EXPECT_EQ(with("measurements:\n  a.force_z: {sensor: ft}\n"),
            "robot.yaml:13:14: error: field 'measurements.a.force_z.value': missing");
  EXPECT_EQ(
      with("measurements:\n  a.force_z: {sensor: ft, value: fz, max_age_ms: -1}\n"),
      "robot.yaml:13:50: error: field 'measurements.a.force_z.max_age_ms': out of range [0, 3.6e+06] (value "
      "'-1')");
  EXPECT_EQ(
      with("measurements:\n  a.force_z: {sensor: ft, value: fz, age: 1}\n"),
      "robot.yaml:13:38: error: field 'measurements.a.force_z.age': unknown field (known: sensor, value, "
      "max_age_ms) (value 'age')");
  EXPECT_EQ(with("measurements: [a]\n"),
            "robot.yaml:12:15: error: field 'measurements': expected a mapping: task measurement -> {sensor, "
            "value, "
            "max_age_ms}");
}

TEST(HalConfig, MissingFileIsAClearError) {
  try {
    load_hal_config("/nonexistent/robot.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(
        e.what(),
        "/nonexistent/robot.yaml: error: cannot read the hardware configuration file: No such file or "
        "directory");
  }
}

std::string load_error(const std::string& path) {
  try {
    (void)load_hal_config(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

/// A file of its own in the test's temporary directory.
std::string temp_path(const std::string& name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/tasc_test_hal_config_" + std::to_string(getpid()) + "_" +
         name;
}

TEST(HalConfig, OnlyRegularFilesWithinTheSizeLimitAreRead) {
  // A directory (was: "expected a mapping"), a device that never ends (was: std::bad_alloc
  // after reading without limit), a FIFO without a writer (was: waiting for one forever).
  EXPECT_EQ(load_error("/"), "/: error: cannot read the hardware configuration file: it is a directory");
  EXPECT_EQ(
      load_error("/dev/zero"),
      "/dev/zero: error: cannot read the hardware configuration file: not a regular file (a device, FIFO "
      "or socket)");
  const std::string fifo = temp_path("fifo");
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  EXPECT_EQ(load_error(fifo),
            fifo +
                ": error: cannot read the hardware configuration file: not a regular file (a "
                "device, FIFO or socket)");
  ::unlink(fifo.c_str());

  // The limit: a file one byte over it is refused with its size and the limit; one at it is read.
  const std::string big = temp_path("big.yaml");
  const std::string text = "backend: sim\ndrives:\n  - {node_id: 1, coordinate: j26}\n";
  {
    std::ofstream out(big);
    out << text << '#' << std::string(kMaxConfigFileBytes - text.size() - 1, 'x');
  }
  EXPECT_EQ(load_error(big), "no error");  // exactly 1 MiB
  {
    std::ofstream out(big, std::ios::app);
    out << 'x';
  }
  EXPECT_EQ(load_error(big),
            big +
                ": error: cannot read the hardware configuration file: 1048577 bytes, more than "
                "the limit of 1048576 bytes");
  ::unlink(big.c_str());
}

TEST(HalConfig, TheReaderTakesItsLimit) {
  const std::string path = temp_path("small.yaml");
  {
    std::ofstream out(path);
    out << std::string(100, '#');
  }
  EXPECT_EQ(read_config_file(path, 100), std::string(100, '#'));
  try {
    (void)read_config_file(path, 99);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              path +
                  ": error: cannot read the hardware configuration file: 100 bytes, more "
                  "than the limit of 99 bytes");
  }
  ::unlink(path.c_str());
}

}  // namespace
