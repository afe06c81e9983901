// Drives described by EDS / DCF files: the configuration's fields (mode, eds, dcf, sdo,
// rpdo, tpdo), the SDO plan in CiA 301's order, every write the description forbids as a
// start-up error naming node, object and EDS line, and the master against simulated drives
// that load the same files: position and torque mode, the DCF's values applied.
#include "hal/master_bring_up.hpp"

#include <gtest/gtest.h>
#include <tasc/hal/canopen/master.hpp>
#include <tasc/hal/canopen/simulated_drive.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/realtime/allocation_counter.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace {
using namespace tasc::hal;
using namespace tasc::hal::canopen;

const std::string eds_dir = std::string(TASC_SOURCE_DIR) + "/tests/hal/eds/";
const std::string eds = eds_dir + "cia402_drive.eds";
const std::string dcf = eds_dir + "cia402_drive_node3.dcf";

const std::string head = "backend: socketcan\ncanopen: {interface: vcan0}\ndrives:\n";

std::string error_of(const std::string& text) {
  return tasc::hal::test::config_error_of(text, "robot.yaml");
}

TEST(DriveDescription, ThePlanFollowsCia301sOrder) {
  const HalConfig c = parse_hal_config(head + "  - {node_id: 3, coordinate: j1, mode: position, dcf: " + dcf +
                                           ", sdo: [{index: 0x6085, sub_index: 0, value: 300000}]}\n",
                                       "robot.yaml");
  const DriveConfig& d = c.drives[0];
  EXPECT_EQ(d.mode, DriveMode::position);
  ASSERT_NE(d.description, nullptr);
  EXPECT_TRUE(d.description->dcf);
  ASSERT_EQ(d.sdo.size(), 1u);
  EXPECT_EQ(d.sdo[0].size, 4);  // UNSIGNED32 from the DCF
  const auto plan = sdo_plan(d, c.canopen);
  std::vector<std::string> got;
  char b[48];
  for (const auto& w : plan) {
    std::snprintf(b, sizeof b, "%04X:%u=%llX", static_cast<unsigned>(w.index),
                  static_cast<unsigned>(w.subindex), static_cast<unsigned long long>(w.value));
    got.push_back(b);
  }
  const std::vector<std::string> want = {
      "6083:0=1388",     "6085:0=30D40",  // the DCF's ParameterValues (0x1000 is read-only: not written)
      "6085:0=493E0",                     // the sdo list
      "6060:0=8",                         // the mode
      "1400:1=80000203", "1400:2=1",     "1600:0=0",        "1600:1=60400010",
      "1600:2=607A0020", "1600:0=2",
      "1400:1=203",  // RPDO1: disable, transmission, count 0, entries, count, enable
      "1800:1=80000183", "1800:2=1",     "1A00:0=0",        "1A00:1=60410010",
      "1A00:2=60640020", "1A00:0=2",     "1800:1=183",      "1801:1=80000283",
      "1801:2=1",        "1A01:0=0",     "1A01:1=606C0020", "1A01:2=60610008",
      "1A01:0=2",        "1801:1=283",   "1017:0=14",       "1016:1=7F0064"};
  EXPECT_EQ(got, want);
  EXPECT_EQ(check_sdo_plan(d, plan, nullptr), "");
}

TEST(DriveDescription, AWriteTheEdsForbidsIsAStartUpErrorNamingNodeObjectAndLine) {
  EXPECT_EQ(error_of(head + "  - name: joint3\n    coordinate: arm.q3\n    node_id: 3\n    eds: " + eds +
                     "\n    sdo:\n      - {index: 0x6083, sub_index: 0, value: 200000}\n"),
            "robot.yaml:9:1: error: field 'drives[0].sdo[0]': node 3 (drive 'joint3'): SDO write 0x6083:00 = "
            "200000 "
            "refused by its EDS: " +
                eds + ":527: object 0x6083:00 'Profile acceleration': 200000 is above HighLimit 100000");
  // A write of the master's own plan: the heartbeat, with an EDS where 0x1017 is read-only.
  EXPECT_EQ(
      error_of("backend: socketcan\ncanopen:\n  heartbeat_producer_ms: 20\ndrives:\n  - {node_id: 2, "
               "coordinate: j1, eds: " +
               eds_dir + "ro_heartbeat.eds}\n"),
      "robot.yaml:3:1: error: field 'canopen.heartbeat_producer_ms': node 2 (drive 'drive2'): SDO write "
      "0x1017:00 = 20 refused by its EDS: " +
          eds_dir +
          "ro_heartbeat.eds:107: object 0x1017:00 'Producer heartbeat time' is AccessType=ro (not "
          "writable)");
  // The mode is checked too (0x6060 HighLimit 9 in that EDS).
  EXPECT_NE(error_of(head +
                     "  - {node_id: 2, coordinate: j1, mode: torque, torque_gain: 1, rated_torque: 1, eds: " +
                     eds_dir + "csv_only.eds}\n")
                .find("field 'drives[0].mode': node 2 (drive 'drive2'): SDO write 0x6060:00 = 10 refused by "
                      "its EDS: " +
                      eds_dir + "csv_only.eds:"),
            std::string::npos);
}

TEST(DriveDescription, FieldErrorsNameFileLineFieldAndValue) {
  const auto drive = [](const std::string& fields) {
    return head + "  - {node_id: 3, coordinate: j1, " + fields + "}\n";
  };
  EXPECT_NE(error_of(drive("mode: speed"))
                .find("field 'drives[0].mode': expected one of 'velocity', 'position', 'torque'"),
            std::string::npos);
  EXPECT_EQ(parse_hal_config(drive("mode: 8"), "x").drives[0].mode,
            DriveMode::position);  // CiA 402's numbers
  EXPECT_EQ(parse_hal_config(drive("mode: 10, torque_gain: 1, rated_torque: 2"), "x").drives[0].mode,
            DriveMode::torque);
  EXPECT_NE(error_of(drive("eds: a.eds, dcf: b.dcf")).find("a drive has either 'eds' or 'dcf', not both"),
            std::string::npos);
  EXPECT_NE(
      error_of(drive("eds: /nonexistent.eds"))
          .find("field 'drives[0].eds': node 3: /nonexistent.eds: error: cannot read the device description"),
      std::string::npos);
  EXPECT_NE(error_of(drive("dcf: " + eds)).find("has no [DeviceComissioning]: an EDS, give it as 'eds'"),
            std::string::npos);
  EXPECT_NE(error_of(head + "  - {node_id: 4, coordinate: j1, dcf: " + dcf + "}\n")
                .find("cia402_drive_node3.dcf:15: error: [DeviceComissioning] NodeID 3, but the "
                      "configuration's node_id is 4"),
            std::string::npos);
  EXPECT_NE(error_of(drive("mode: torque, rated_torque: 1"))
                .find("field 'drives[0].torque_gain': missing: mode torque needs the velocity loop's gain"),
            std::string::npos);
  EXPECT_NE(error_of(drive("sdo: [{index: 0x6083, value: 1}]"))
                .find("field 'drives[0].sdo[0].type': missing: without the drive's 'eds' or 'dcf' give the "
                      "object's type"),
            std::string::npos);
  EXPECT_EQ(error_of(drive("sdo: [{index: 0x6083, value: 1, type: UNSIGNED32}]")), "no error");
  EXPECT_NE(error_of(drive("sdo: [{index: 0x6083, value: 70000, type: UNSIGNED16}]"))
                .find("field 'drives[0].sdo[0].value': out of range 0..65535 (value '70000')"),
            std::string::npos)
      << error_of(drive("sdo: [{index: 0x6083, value: 70000, type: UNSIGNED16}]"));
  EXPECT_NE(error_of(drive("sdo: [{index: 0x6060, value: 8, type: INTEGER8}]"))
                .find("0x6060:00 is set by 'mode', not by the sdo list"),
            std::string::npos);
  EXPECT_NE(error_of(drive("sdo: [{index: 0x1A00, sub_index: 1, value: 8, type: UNSIGNED32}]"))
                .find("0x1A00:01 is set by 'rpdo / tpdo', not by the sdo list"),
            std::string::npos);
  EXPECT_NE(error_of(drive("eds: " + eds + ", sdo: [{index: 0x2000, value: 1}]"))
                .find("node 3 (drive 'drive3'): object 0x2000:00 is not in its EDS " + eds),
            std::string::npos);
  EXPECT_NE(error_of(drive("eds: " + eds + ", sdo: [{index: 0x6083, value: 1, type: UNSIGNED16}]"))
                .find("UNSIGNED16, but " + eds + ":520 says UNSIGNED32"),
            std::string::npos);
}

TEST(DriveDescription, PdoMappingFromTheConfiguration) {
  const std::string rpdo = "rpdo: {1: {mapping: [{index: 0x6040}, {index: 0x60FF}]}}";
  const std::string tpdo =
      "tpdo: {1: {cob_id: 0x190, mapping: [{index: 0x6041}, {index: 0x606C}]}, 2: {enabled: false}, 3: "
      "{mapping: "
      "[{index: 0x6064}]}}";
  // The test drive's EDS has two TPDOs: a third is refused, naming it.
  EXPECT_EQ(
      error_of(head + "  - {node_id: 3, coordinate: j1, eds: " + eds + ", " + rpdo + ", " + tpdo + "}\n"),
      "robot.yaml:4:1: error: field 'drives[0].tpdo.3': node 3 (drive 'drive3'): SDO write 0x1802:01 = "
      "2147484547 refused by its EDS: " +
          eds + ": object 0x1802:01 is not in the description");
  const HalConfig c =
      parse_hal_config(head + "  - {node_id: 3, coordinate: j1, " + rpdo + ", " + tpdo + "}\n", "x");
  const DriveConfig& d = c.drives[0];
  ASSERT_EQ(d.tpdo.size(), 3u);
  EXPECT_EQ(d.tpdo1_cob_id, 0x190u);
  EXPECT_EQ(d.tpdo2_cob_id, 0x190u);  // velocity actual is in TPDO1 here
  EXPECT_EQ(d.rpdo1_cob_id, 0x203u);  // auto
  EXPECT_EQ(d.tpdo[0].bytes(), 6);
  EXPECT_EQ(d.tpdo[2].cob_id, 0x383u);  // auto: 0x380 + node
  const auto plan = sdo_plan(d, c.canopen);
  int disabled_tpdo2 = 0;
  for (const auto& w : plan) disabled_tpdo2 += w.index == 0x1801;
  EXPECT_EQ(disabled_tpdo2, 1);  // only its COB-ID, invalid
  const auto drive = [](const std::string& fields) {
    return head + "  - {node_id: 3, coordinate: j1, " + fields + "}\n";
  };
  EXPECT_NE(
      error_of(drive("rpdo: {1: {mapping: [{index: 0x6040}]}}"))
          .find(
              "field 'drives[0].rpdo': 0x60FF (target velocity, mode velocity) is mapped in no enabled PDO"),
      std::string::npos);
  EXPECT_NE(error_of(drive("mode: position, " + rpdo))
                .find("0x607A (target position, mode position) is mapped in no enabled PDO"),
            std::string::npos);
  EXPECT_NE(error_of(drive("tpdo: {1: {mapping: [{index: 0x6041}, {index: 0x6064}]}}"))
                .find("0x606C (velocity actual value) is mapped in no enabled PDO"),
            std::string::npos);
  EXPECT_NE(
      error_of(
          drive("tpdo: {1: {mapping: [{index: 0x6064}, {index: 0x606C}, {index: 0x6041}, {index: 0x6077}]}}"))
          .find("field 'drives[0].tpdo.1.mapping': 96 bits exceed the 64 of a CAN frame"),
      std::string::npos);
  EXPECT_NE(error_of(drive("tpdo: {5: {mapping: [{index: 0x6041}]}}"))
                .find("field 'drives[0].tpdo': out of range 1..4 (value '5')"),
            std::string::npos);
  EXPECT_NE(
      error_of(drive("tpdo: {1: {transmission: 2, mapping: [{index: 0x6041}, {index: 0x6064}]}, 2: {mapping: "
                     "[{index: 0x606C}]}}"))
          .find("the TPDO with the statusword must have transmission 1"),
      std::string::npos);
  EXPECT_NE(error_of(drive("eds: " + eds + ", tpdo: {1: {mapping: [{index: 0x6083}]}}"))
                .find("node 3: object 0x6083:00 'Profile acceleration' is not mappable: " + eds +
                      ":520 PDOMapping=0"),
            std::string::npos);
  EXPECT_NE(error_of(drive("eds: " + eds + ", rpdo: {1: {mapping: [{index: 0x6040}, {index: 0x6041}]}}"))
                .find("node 3: object 0x6041:00 'Statusword' is AccessType=ro at " + eds + ":"),
            std::string::npos);
  EXPECT_NE(error_of(drive("rpdo: {1: {mapping: [{index: 0x6040}, {index: 0x2100}]}}"))
                .find("field 'drives[0].rpdo.1.mapping[1].bits': missing"),
            std::string::npos);
  EXPECT_NE(error_of(drive("rpdo1_cob_id: 0x300, " + rpdo)).find("with 'rpdo'/'tpdo' the COB-IDs are theirs"),
            std::string::npos);
  EXPECT_NE(
      error_of(head + "  - {node_id: 3, coordinate: j1, " + tpdo + "}\n  - {node_id: 16, coordinate: j2}\n")
          .find("COB-ID 0x190 used twice"),
      std::string::npos);
}

// ----- the master against simulated drives that load the same files ------------------------

class DescribedDrives : public ::testing::Test {
 protected:
  DescribedDrives()
      : config(parse_hal_config("backend: socketcan\ncanopen: {interface: vcan0, sync_period_ms: 2}\n"
                                "drive_defaults: {gear_ratio: 100}\ndrives:\n"
                                "  - {name: p, coordinate: j1, node_id: 1, mode: position, eds: " +
                                    eds +
                                    "}\n  - {name: t, coordinate: j2, node_id: 2, mode: torque, torque_gain: "
                                    "0.5, rated_torque: 2, eds: " +
                                    eds + "}\n  - {name: d, coordinate: j3, node_id: 3, dcf: " + dcf + "}\n",
                                "robot.yaml")),
        net(2),
        master(config, net.endpoint(0)),
        drives(config, net.endpoint(1)),
        velocity(config.drives.size(), 0.0) {
    drives.power_on(now);
  }
  void settle(std::int64_t ns) {
    const std::int64_t end = now + ns;
    while (now < end) drives.process(now += 100'000);
  }
  void cycle() {
    settle(2'000'000);
    master.read(now);
    master.write(now, velocity);
  }
  void bring_up() {
    ASSERT_TRUE(tasc::hal::test::bring_up_master(
        master, now, [&](std::int64_t ns) { settle(ns); }, [&] { cycle(); }));
  }
  HalConfig config;
  InMemoryCanNetwork net;
  CanopenMaster master;
  SimulatedDriveSet drives;
  std::int64_t now = 1'000'000'000;
  std::vector<double> velocity;
};

TEST_F(DescribedDrives, PositionModeIntegratesTheVelocityCommand) {
  bring_up();
  EXPECT_EQ(drives.drive(0).mode(), 8);
  EXPECT_EQ(drives.drive(1).mode(), 10);
  EXPECT_EQ(drives.drive(2).mode(), 9);
  const double q0 = master.drive(0).position;
  velocity = {0.5, 0, 0};
  for (int k = 0; k < 500; ++k) cycle();  // 1 s
  // 500 SYNC periods of 0.5 rad/s: the target moved 0.5 rad; the drive reaches each target
  // at the next SYNC and the master reads it one TPDO later.
  EXPECT_NEAR(drives.drive(0).position_rad() - q0, 0.5, 0.5 * 0.002 * 2 + 1e-3);
  EXPECT_NEAR(master.drive(0).position - q0, 0.5, 0.5 * 0.002 * 3 + 1e-3);
  EXPECT_NEAR(master.drive(0).velocity, 0.5, 0.01);
  // Standing still: the target stays where it is.
  velocity = {0, 0, 0};
  for (int k = 0; k < 10; ++k) cycle();
  const double held = drives.drive(0).position_rad();
  for (int k = 0; k < 100; ++k) cycle();
  EXPECT_NEAR(drives.drive(0).position_rad(), held, 1e-4);
}

TEST_F(DescribedDrives, TorqueModeIsAVelocityLoopClosedByTheMaster) {
  bring_up();
  velocity = {0, 0.4, 0};
  for (int k = 0; k < 1000; ++k) cycle();  // 2 s; time constant inertia / gain = 0.05 / 0.5 = 0.1 s
  EXPECT_NEAR(drives.drive(1).velocity_rad_s(), 0.4, 0.02);
  EXPECT_NEAR(master.drive(1).velocity, 0.4, 0.02);
  // The command: gain * (v - measured) in 1/1000 of the rated torque, limited to max_torque.
  EXPECT_EQ(master.to_target_torque(1, 0.4, 0.0), 100);     // 0.5 * 0.4 / 2 * 1000
  EXPECT_EQ(master.to_target_torque(1, 1.0, -10.0), 1000);  // max_torque = rated_torque
  EXPECT_EQ(master.to_target_torque(1, std::nan(""), 0.0), 0);
  // The mode's velocity loop does not allocate either.
  tasc::realtime::AllocationCounts n;
  {
    tasc::realtime::AllocationGuard guard;
    for (int k = 0; k < 50; ++k) {
      now += 2'000'000;
      master.read(now);
      master.write(now, velocity);
    }
    n = guard.counts();
  }
  EXPECT_EQ(n.allocations, 0);
}

TEST_F(DescribedDrives, TheDcfsValuesAreWrittenAtConfiguration) {
  EXPECT_EQ(drives.drive(2).od_value(0x6083, 0), 10000u);  // the EDS's DefaultValue at power-on
  bring_up();
  EXPECT_EQ(drives.drive(2).od_value(0x6083, 0), 5000u);
  EXPECT_EQ(drives.drive(2).od_value(0x6085, 0), 200000u);
  EXPECT_EQ(drives.drive(0).od_value(0x6083, 0), 10000u);  // an EDS: nothing of it written
  EXPECT_EQ(drives.drive(1).od_value(0x6076, 0), 2000u);   // rated torque in mN m
}

TEST_F(DescribedDrives, TheSimulatedDriveEnforcesItsDescription) {
  // An SDO client that ignores the description: the simulated drive answers as the EDS says.
  CanBus& client = net.endpoint(0);
  const auto write = [&](std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
    client.send(encode_sdo({SdoKind::download_request, 3, index, sub, value, size}, false));
    settle(200'000);
    CanFrame f;
    std::uint32_t answer = 0xFFFFFFFF;
    while (client.receive(f))
      if (const auto m = decode_sdo(f, true); m && m->node == 3)
        answer = m->kind == SdoKind::abort ? m->value : 0;
    return answer;
  };
  EXPECT_EQ(write(0x6083, 0, 200000, 4), 0x06090031u);  // above HighLimit
  EXPECT_EQ(write(0x6083, 0, 0, 4), 0x06090032u);       // below LowLimit
  EXPECT_EQ(write(0x6083, 0, 100, 2), 0x06070010u);     // length
  EXPECT_EQ(write(0x6041, 0, 6, 2), 0x06010002u);       // read only
  EXPECT_EQ(write(0x2000, 0, 1, 4), 0x06020000u);       // not in the EDS
  EXPECT_EQ(write(0x6071, 0, 0xF448, 2), 0u);           // -3000: LowLimit, a signed INTEGER16
  EXPECT_EQ(write(0x6071, 0, 0xF447, 2), 0x06090032u);  // -3001
}

TEST(DescribedMaster, APlanTheDescriptionForbidsIsNeverSent) {
  // A configuration made in code, not by the parser: the master checks its plan itself.
  HalConfig c = parse_hal_config(head + "  - {node_id: 3, coordinate: j1, eds: " + eds + "}\n", "robot.yaml");
  c.drives[0].sdo.push_back({0x6083, 0, 200000, 4, "drives[0].sdo[0]"});
  InMemoryCanNetwork net(2);
  CanopenMaster master(c, net.endpoint(0));
  EXPECT_NE(master.plan_error(0).find("SDO write 0x6083:00 = 200000 refused by its EDS"), std::string::npos);
  master.configure(1'000'000'000);
  EXPECT_EQ(master.fault().kind, FaultKind::sdo_refused);
  EXPECT_EQ(master.fault().node, 3);
  CanFrame f;
  EXPECT_FALSE(net.endpoint(1).receive(f)) << "a frame went out";
}

}  // namespace

namespace {

TEST(DriveDescription, Ros2CanopensBusYmlLayout) {
  const HalConfig c = load_hal_config(std::string(TASC_SOURCE_DIR) + "/tests/hal/configs/bus_yml_style.yaml");
  EXPECT_EQ(c.canopen.master_node_id, 127);
  EXPECT_DOUBLE_EQ(c.canopen.sync_period_s, 0.01);
  EXPECT_EQ(c.canopen.master_heartbeat_ms, 50);
  ASSERT_EQ(c.drives.size(), 3u);
  EXPECT_EQ(c.drives[0].name, "joint1");  // the node's key
  EXPECT_EQ(c.drives[0].field, "nodes.joint1");
  EXPECT_EQ(c.drives[0].mode, DriveMode::position);
  EXPECT_EQ(c.drives[1].gear_ratio, 100);
  ASSERT_NE(c.drives[1].description, nullptr);  // defaults.eds, resolved with node 2
  EXPECT_EQ(c.drives[1].description->find(0x1800, 1)->default_value, 0x80000182);
  ASSERT_EQ(c.drives[1].sdo.size(), 1u);  // the defaults' list
  EXPECT_TRUE(c.drives[2].sdo.empty());   // its own (empty) list replaces it
  EXPECT_TRUE(c.drives[2].description->dcf);
  // bus.yml fields tasc has no use for are errors that say so; a layout mixed with tasc's is refused.
  const auto err = [](const std::string& text) {
    try {
      parse_hal_config(text, "bus.yml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(
      err("backend: socketcan\nmaster: {driver: ros2_canopen::MasterDriver}\nnodes: {j: {node_id: 1, "
          "coordinate: q}}\n"),
      "bus.yml:2:18: error: field 'master.driver': a ros2_canopen launch field: tasc loads no driver plugins "
      "(remove it) (value 'ros2_canopen::MasterDriver')");
  EXPECT_NE(
      err("backend: socketcan\nmaster: {sync_period: 10000, sync_period_ms: 10}\nnodes: {j: {node_id: 1, "
          "coordinate: q}}\n")
          .find("field 'master.sync_period': give either 'sync_period_ms' or 'sync_period', not both"),
      std::string::npos);
  EXPECT_NE(err("backend: socketcan\nmaster: {sync_period: 50}\nnodes: {j: {node_id: 1, coordinate: q}}\n")
                .find("field 'master.sync_period': out of range [100, 1e+06] us (value '50')"),
            std::string::npos);
  EXPECT_NE(err("backend: socketcan\ndrives: [{node_id: 1, coordinate: q}]\nnodes: {j: {node_id: 2, "
                "coordinate: r}}\n")
                .find("field 'nodes': give either 'drives' or 'nodes' (ros2_canopen's name), not both"),
            std::string::npos);
  EXPECT_NE(err("backend: socketcan\nnodes: {j: {node_id: 1, coordinate: q, eds: nowhere.eds}}\n")
                .find("bus.yml:2:45: error: field 'nodes.j.eds': node 1: nowhere.eds: error: cannot read"),
            std::string::npos);
  EXPECT_NE(err("backend: socketcan\ncanopen: {sync_period: 2}\ndrives: [{node_id: 1, coordinate: q}]\n")
                .find("field 'canopen.sync_period': unknown field"),
            std::string::npos);  // bus.yml's names only under 'master'
}

}  // namespace

namespace {

TEST(DriveDescription, TheDocumentedTorqueDriveParses) {
  // docs/hal.md "Device descriptions": a torque-mode drive with its own PDOs.
  const HalConfig c = parse_hal_config(
      "backend: socketcan\ncanopen: {interface: vcan0}\ndrives:\n  - name: joint2\n    coordinate: arm.q2\n"
      "    node_id: 2\n    mode: torque\n    torque_gain: 2.0\n    rated_torque: 1.0\n    eds: " +
          eds +
          "\n    rpdo:\n      1: {mapping: [{index: 0x6040}, {index: 0x6071}]}\n    tpdo:\n"
          "      1: {cob_id: auto, transmission: 1, mapping: [{index: 0x6041}, {index: 0x6064}]}\n"
          "      2: {mapping: [{index: 0x606C}, {index: 0x6077}]}\n",
      "robot.yaml");
  const DriveConfig& d = c.drives[0];
  EXPECT_EQ(d.mode, DriveMode::torque);
  EXPECT_DOUBLE_EQ(d.max_torque, 1.0);
  ASSERT_EQ(d.rpdo.size(), 1u);
  EXPECT_EQ(d.rpdo[0].mapping[1].bits, 16);  // 0x6071 INTEGER16, from the EDS
  EXPECT_EQ(d.tpdo[1].bytes(), 6);
  EXPECT_EQ(check_sdo_plan(d, sdo_plan(d, c.canopen), nullptr), "");
}

}  // namespace

namespace {

TEST(DriveDescription, ASensorNodesValuesAreWhereItsTpdosMapThem) {
  const std::string head =
      "backend: socketcan\ncanopen: {interface: vcan0}\ndrives:\n  - {node_id: 1, coordinate: j1}\n"
      "sensors:\n  - name: ft\n    kind: canopen\n    node_id: 20\n    eds: " +
      eds_dir + "ft_sensor.eds\n    values:\n";
  const std::string ok =
      "      - {name: fz, cob_id: 0x194, byte: 0, type: INTEGER16}\n"
      "      - {name: ty, cob_id: 0x194, byte: 4, type: INTEGER16}\n";
  const HalConfig c = parse_hal_config(head + ok, "robot.yaml");
  ASSERT_NE(c.sensors[0].description, nullptr);
  EXPECT_EQ(error_of(head + "      - {name: fz, cob_id: 0x195, byte: 0, type: INTEGER16}\n"),
            "robot.yaml:11:28: error: field 'sensors[0].values[0].cob_id': node 20: COB-ID 0x195 is no "
            "enabled TPDO of " +
                eds_dir + "ft_sensor.eds (0x1800:01 = 0x194) (value '0x195')");
  EXPECT_EQ(error_of(head + "      - {name: fz, cob_id: 0x194, byte: 1, type: INTEGER16}\n"),
            "robot.yaml:11:41: error: field 'sensors[0].values[0].byte': node 20: no object of " + eds_dir +
                "ft_sensor.eds's mapping 0x1A00 starts at byte 1 (value '1')");
  EXPECT_EQ(error_of(head + "      - {name: tx, cob_id: 0x194, byte: 2, type: UNSIGNED32}\n"),
            "robot.yaml:11:50: error: field 'sensors[0].values[0].type': node 20: UNSIGNED32, but " +
                eds_dir + "ft_sensor.eds:85 maps 'Tx' (INTEGER16) at byte 2 (value 'UNSIGNED32')");
}

}  // namespace
