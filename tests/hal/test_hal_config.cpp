// The hardware configuration: the shipped examples parse, unit conversion, and every
// error names file:line:column, the field and the value.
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
  try {
    parse_hal_config(text, "robot.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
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
  const HalConfig c =
      parse_hal_config(head + "  - {node_id: 3, rpdo1_cob_id: 0x310, tpdo1_cob_id: 0x290}\n", "x");
  EXPECT_EQ(c.drives[0].rpdo1_cob_id, 0x310u);
  EXPECT_EQ(c.drives[0].tpdo1_cob_id, 0x290u);
  EXPECT_EQ(c.drives[0].name, "drive3");
}

TEST(HalConfig, ErrorsNameFileLineFieldAndValue) {
  EXPECT_EQ(error_of(head + "  - {node_id: 300}\n"),
            "robot.yaml:3:15: error: field 'drives[0].node_id': out of range 1..127 (value '300')");
  EXPECT_EQ(error_of("backend: can\ndrives: []\n"),
            "robot.yaml:1:10: error: field 'backend': expected 'sim' or 'socketcan' (value 'can')");
  EXPECT_EQ(error_of(head + "  - {node_id: 1}\n  - {node_id: 1}\n"),
            "robot.yaml:4:15: error: field 'drives[1].node_id': duplicate node id (value '1')");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, gear_ratio: -2}\n"),
            "robot.yaml:3:30: error: field 'drives[0].gear_ratio': out of range (0, 1e+06] (value '-2')");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, encoder_counts: lots}\n"),
            "robot.yaml:3:34: error: field 'drives[0].encoder_counts': not an integer (value 'lots')");
  const std::string unknown =
      error_of("backend: sim\ncanopen:\n  sync_period: 2\ndrives:\n  - {node_id: 1}\n");
  EXPECT_NE(unknown.find("robot.yaml:3:3: error: field 'canopen.sync_period': unknown field"),
            std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("sync_period_ms"), std::string::npos);  // the known fields are listed
  EXPECT_NE(error_of("backend: sim\ncanopen:\n  heartbeat_producer_ms: 100\n  heartbeat_consumer_ms: "
                     "50\ndrives:\n  - {node_id: 1}\n")
                .find("robot.yaml:4:26: error: field 'canopen.heartbeat_consumer_ms': must exceed "
                      "heartbeat_producer_ms"),
            std::string::npos);
  EXPECT_NE(error_of("backend: sim\ncanopen:\n  sync_period_ms: 0\ndrives:\n  - {node_id: 1}\n")
                .find("robot.yaml:3:19: error: field 'canopen.sync_period_ms'"),
            std::string::npos);
  EXPECT_NE(error_of(head + "  - {node_id: 1, kind: wheel}\n").find("exactly 2 wheels"), std::string::npos);
  EXPECT_NE(
      error_of(head + "  - {node_id: 1, kind: wheel}\n  - {node_id: 2, kind: wheel}\n  - {node_id: 3}\n")
          .find("robot.yaml:5:5: error: field 'drives[2].kind': joints must come before the wheels"),
      std::string::npos);
  EXPECT_NE(error_of(head + "  - {name: a, node_id: 1}\n").find("no error"), std::string::npos);
  EXPECT_NE(error_of("backend: sim\n").find("robot.yaml:1:1: error: field 'drives': missing"),
            std::string::npos);
  EXPECT_NE(
      error_of(head + "  - {node_id: 1, encoder_counts: 1048576, gear_ratio: 1000, max_velocity: 100}\n")
          .find("field 'drives[0].max_velocity': exceeds the 32-bit target velocity"),
      std::string::npos);
  EXPECT_NE(error_of("backend: [sim\n").find("robot.yaml:"),
            std::string::npos);  // YAML syntax, with a position
  EXPECT_NE(error_of(head + "  - {node_id: 1, rpdo1_cob_id: 0x181}\n  - {node_id: 2, tpdo1_cob_id: 0x181}\n")
                .find("COB-ID 0x181 used twice"),
            std::string::npos);
}

TEST(HalConfig, NonScalarKeysAreErrorsAtTheirPosition) {
  // Was yaml-cpp's "bad conversion" without file or field, escaping as a YAML::Exception.
  EXPECT_EQ(error_of("backend: sim\n[a, b]: 1\ndrives:\n  - {node_id: 1}\n"),
            "robot.yaml:2:1: error: a key is a list, expected a name");
  EXPECT_EQ(error_of("backend: sim\ncart:\n  {track: 1}: 2\ndrives:\n  - {node_id: 1}\n"),
            "robot.yaml:3:3: error: a key in field 'cart' is a mapping, expected a name");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, [2]: 3}\n"),
            "robot.yaml:3:18: error: a key in field 'drives[0]' is a list, expected a name");
  EXPECT_EQ(error_of("backend: sim\ndrive_defaults:\n  ? [gear_ratio]\n  : 2\ndrives:\n  - {node_id: 1}\n"),
            "robot.yaml:3:5: error: a key in field 'drive_defaults' is a list, expected a name");
  EXPECT_EQ(error_of("backend: sim\n~: 1\ndrives:\n  - {node_id: 1}\n"),
            "robot.yaml:2:1: error: a key is empty, expected a name");
}

TEST(HalConfig, AFieldGivenTwiceIsAnError) {
  EXPECT_EQ(error_of("backend: sim\nbackend: socketcan\ndrives:\n  - {node_id: 1}\n"),
            "robot.yaml:2:1: error: field 'backend': given twice (value 'backend')");
  EXPECT_EQ(error_of(head + "  - {node_id: 1, node_id: 2}\n"),
            "robot.yaml:3:18: error: field 'drives[0].node_id': given twice (value 'node_id')");
}

// The master sends its heartbeat with a SYNC: a period that is not a multiple of the SYNC
// period would come every 40 or 60 ms for 50 ms (issue 11), so it is an error; the consumer
// times written to the drives (0x1016) and the master's own watch must leave one SYNC
// period of jitter above the produced period.
TEST(HalConfig, HeartbeatTimingMustFitTheSyncPeriod) {
  const auto canopen = [](const std::string& fields) {
    return error_of("backend: socketcan\ncanopen:\n  sync_period_ms: 20\n" + fields +
                    "drives:\n  - {node_id: 1}\n");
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
      "  heartbeat_producer_ms: 50\n  heartbeat_consumer_ms: 71\ndrives:\n  - {node_id: 1}\n",
      "robot.yaml");
  EXPECT_EQ(ok.canopen.master_heartbeat_ms, 60);
  EXPECT_EQ(ok.canopen.on_exit_nmt, ExitNmt::pre_operational);  // the default
}

TEST(HalConfig, OnExitNmtAndStopTimeout) {
  const auto with = [](const std::string& fields) {
    return parse_hal_config("backend: socketcan\ncanopen:\n" + fields + "drives:\n  - {node_id: 1}\n",
                            "robot.yaml");
  };
  EXPECT_EQ(with("  on_exit_nmt: stopped\n").canopen.on_exit_nmt, ExitNmt::stopped);
  EXPECT_EQ(with("  on_exit_nmt: reset_communication\n").canopen.on_exit_nmt, ExitNmt::reset_communication);
  EXPECT_EQ(with("  stop_timeout_ms: 250\n").canopen.stop_timeout_ms, 250);
  EXPECT_EQ(error_of("backend: socketcan\ncanopen:\n  on_exit_nmt: operational\ndrives:\n  - {node_id: 1}\n"),
            "robot.yaml:3:16: error: field 'canopen.on_exit_nmt': expected 'pre_operational', 'stopped' or "
            "'reset_communication' (value 'operational')");
  EXPECT_EQ(error_of("backend: socketcan\ncanopen:\n  stop_timeout_ms: 0\ndrives:\n  - {node_id: 1}\n"),
            "robot.yaml:3:20: error: field 'canopen.stop_timeout_ms': out of range 1..65535 (value '0')");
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
  const std::string text = "backend: sim\ndrives:\n  - {node_id: 1}\n";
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
