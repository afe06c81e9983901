// The cell file (docs/cell-config.md): the shipped examples and the test cells parse and pass
// the checks a run makes; every key's bad values are a "file:line:column: error: field" naming
// the value; an inline hardware section is read at the cell file's lines; a cell runs.
#include <gtest/gtest.h>
#include <tasc/loop/cell_config.hpp>
#include <tasc/loop/simulation.hpp>

#include <string>

namespace {
using namespace tasc;
using namespace tasc::loop;

const std::string src = TASC_SOURCE_DIR;
const std::string cells = src + "/tests/cell_files";

std::string error_of(const std::string& text) {
  try {
    const CellConfig c = parse_cell_config(text, "cell.yaml");
    (void)check_cell(c.settings, &c);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

std::string load_error(const std::string& path) {
  try {
    const CellConfig c = load_cell_config(path);
    (void)check_cell(c.settings, &c);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(CellConfig, TheShippedSimulatedCell) {
  const CellConfig c = load_cell_config(src + "/config/cells/sim-cell.yaml");
  EXPECT_EQ(c.settings.task, "rosta");
  EXPECT_EQ(c.settings.seconds, 20);
  EXPECT_EQ(c.settings.rate, 1000);
  EXPECT_EQ(c.settings.log_rate, 100);
  EXPECT_TRUE(c.settings.hal_config.empty());
  EXPECT_FALSE(c.settings.hal);
  ASSERT_TRUE(c.paced);
  EXPECT_TRUE(*c.paced);
  EXPECT_EQ(c.settings.teach.at("a.z"), -0.005);
  EXPECT_EQ(c.settings.watchdog_deadline, 0.05);
  EXPECT_EQ(c.settings.progress_interval, 1);
  EXPECT_EQ(c.logging.out.value_or(""), "out/run");
  EXPECT_FALSE(c.dds.enabled.value_or(true));
  EXPECT_EQ(c.settings.stop.ramp_seconds, 0.5);
  const CellCheck r = check_cell(c.settings, &c);
  EXPECT_EQ(r.task, "rosta");
  EXPECT_EQ(r.hal, "built-in");
  EXPECT_EQ(r.backend, "sim");
  EXPECT_EQ(r.measurements_bound, 11);  // every measurement from the world
  EXPECT_TRUE(r.not_checked.empty());
}

TEST(CellConfig, TheShippedCanCell) {
  const CellConfig c = load_cell_config(src + "/config/cells/can-cell.yaml");
  EXPECT_EQ(c.settings.rate, 500);
  EXPECT_EQ(c.hal_file, src + "/config/hal/rosta-sensors.yaml");  // relative to the cell file
  ASSERT_TRUE(c.settings.hal);
  EXPECT_EQ(c.settings.hal->backend, hal::BackendKind::socketcan);
  EXPECT_EQ(c.settings.rt.priority, 80);
  EXPECT_TRUE(c.settings.require_rt);
  EXPECT_TRUE(c.dds.enabled.value_or(false));
  RunSettings s = c.settings;
  s.realtime = true;
  s.sensor_sources = [](const hal::SensorConfig&) -> std::unique_ptr<hal::MeasurementSource> {
    ADD_FAILURE() << "the check makes no source";
    return nullptr;
  };
  const CellCheck r = check_cell(s, &c);
  EXPECT_EQ(r.backend, "socketcan");
  EXPECT_EQ(r.measurements_bound, 8);
  ASSERT_EQ(r.not_checked.size(), 2u);  // the bus, the camera's DDS input
  EXPECT_NE(r.not_checked[0].find("vcan0"), std::string::npos);
  // Without pacing a bus cannot run: the run's own check, at the hardware file's field (without
  // require_rt, which needs the real-time loop itself).
  s.realtime = false;
  s.require_rt = false;
  try {
    (void)check_cell(s, &c);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find("rosta-sensors.yaml:4:1: error: field 'backend': socketcan runs on the "
                                   "bus's clock"),
        std::string::npos)
        << e.what();
  }
}

TEST(CellConfig, InlineHardwareAtTheCellFilesLines) {
  const CellConfig c = load_cell_config(cells + "/good/inline-hal.yaml");
  EXPECT_TRUE(c.hal_inline);
  ASSERT_TRUE(c.settings.hal);
  EXPECT_EQ(c.settings.hal->drives.size(), 8u);
  EXPECT_EQ(c.settings.gains.at("a.force_z"), 3);
  const CellCheck r = check_cell(c.settings, &c);
  EXPECT_EQ(r.hal, "inline");
  EXPECT_EQ(r.measurements_bound, 8);
  EXPECT_EQ(
      load_error(cells + "/bad/inline-hal-unknown-key.yaml"),
      cells +
          "/bad/inline-hal-unknown-key.yaml:5:54: error: field 'hal.drives[0].speed': unknown field (known: "
          "name, coordinate, wheel, kind, node_id, encoder_counts, gear_ratio, max_velocity, rpdo1_cob_id, "
          "tpdo1_cob_id, tpdo2_cob_id, mode, torque_gain, rated_torque, max_torque, eds, dcf, sdo, rpdo, "
          "tpdo) "
          "(value 'speed')");
  // A binding error found after parsing names the inline field at its line.
  EXPECT_EQ(
      error_of("hal:\n  backend: sim\n  drives:\n    - {coordinate: arm.q1, node_id: 1}\n"),
      "cell.yaml:3:1: error: field 'hal.drives': 1 joint drive and 0 wheel drives, the task 'rosta' needs 6 "
      "joint drives and 2 wheel drives");
}

TEST(CellConfig, TheHardwareFileByPath) {
  const CellConfig c = load_cell_config(cells + "/good/hal-by-path.yaml");
  EXPECT_EQ(c.hal_file, src + "/hal/config/sim.yaml");
  EXPECT_EQ(c.settings.hal_config, c.hal_file);
  EXPECT_EQ(check_cell(c.settings, &c).measurements_bound, 8);
  // Not a file it can read: the cell's error at `hal:`.
  const std::string self = cells + "/bad/hal-is-itself.yaml";
  EXPECT_EQ(load_error(self), self +
                                  ":2:6: error: field 'hal': is the cell file itself: name a hardware file, "
                                  "or give the section inline (value 'hal-is-itself.yaml')");
  const std::string dir = cells + "/bad/hal-is-a-directory.yaml";
  EXPECT_EQ(load_error(dir),
            dir + ":2:6: error: field 'hal': " + cells +
                "/bad: error: cannot read the hardware configuration file: it is a directory "
                "(value '../bad')");
  EXPECT_EQ(
      error_of("hal: /dev/zero\n"),
      "cell.yaml:1:6: error: field 'hal': /dev/zero: error: cannot read the hardware configuration file: not "
      "a regular file (a device, FIFO or socket) (value '/dev/zero')");
  EXPECT_EQ(
      error_of("hal: [a.yaml]\n"),
      "cell.yaml:1:6: error: field 'hal': expected the path of a hardware file (relative to the cell file) "
      "or a mapping (inline)");
  // The SYNC period against the rate: the hardware file's field.
  EXPECT_NE(load_error(cells + "/bad/socketcan-rate.yaml")
                .find("rosta-sensors.yaml:8:1: error: field 'canopen.sync_period_ms': 2 ms (500 Hz) is the "
                      "control period, but the run's rate is 1000 Hz"),
            std::string::npos)
      << load_error(cells + "/bad/socketcan-rate.yaml");
}

TEST(CellConfig, TheCellFileItselfIsReadBounded) {
  EXPECT_EQ(
      load_error("/dev/zero"),
      "/dev/zero: error: cannot read the cell configuration file: not a regular file (a device, FIFO or "
      "socket)");
  EXPECT_EQ(load_error("/"), "/: error: cannot read the cell configuration file: it is a directory");
  EXPECT_EQ(error_of(""), "cell.yaml:1:1: error: the cell file is empty (expected a mapping)");
  EXPECT_EQ(error_of("- rate\n"),
            "cell.yaml:1:1: error: field '': expected a mapping (task, rate, hal, realtime, "
            "...)");
  // Deep nesting is yaml-cpp's error, not a crash.
  EXPECT_NE(error_of(std::string(100000, '[')).rfind("cell.yaml:", 0), std::string::npos);
  EXPECT_NE(error_of("a: " + std::string(5000, '{') + "b").rfind("cell.yaml:", 0), std::string::npos);
}

TEST(CellConfig, EveryKeysWorstValues) {
  struct Case {
    const char* text;
    const char* error;
  };
  const Case cases[] = {
      {"rate: .nan\n", "cell.yaml:1:7: error: field 'rate': not a finite number (value '.nan')"},
      {"rate: .inf\n", "cell.yaml:1:7: error: field 'rate': not a finite number (value '.inf')"},
      {"rate: 1e300\n", "cell.yaml:1:7: error: field 'rate': out of range [1, 100000] Hz (value '1e300')"},
      {"seconds: -1\n", "cell.yaml:1:10: error: field 'seconds': out of range (0, 1e+06] s (value '-1')"},
      {"seconds: 0\n", "cell.yaml:1:10: error: field 'seconds': out of range (0, 1e+06] s (value '0')"},
      {"seconds: [1]\n", "cell.yaml:1:10: error: field 'seconds': expected a number"},
      {"log_rate: 2000\n", "cell.yaml:1:11: error: field 'log_rate': above the rate, 1000 Hz (value '2000')"},
      {"seconds: 3000\n",
       "cell.yaml:1:10: error: field 'seconds': 3000 s x log_rate 100 Hz = 300000 rows of the time series, "
       "at most "
       "250000 (lower log_rate) (value '3000')"},
      {"task: [rosta]\n", "cell.yaml:1:7: error: field 'task': expected a non-empty string"},
      {"task: nosuch\n",
       "cell.yaml:1:1: error: field 'task': unknown task 'nosuch' (compiled tasks: rosta, "
       "tripod_laser)"},
      {"rtae: 1\n",
       "cell.yaml:1:1: error: field 'rtae': unknown field (known: task, seconds, rate, log_rate, hal, "
       "realtime, "
       "gains, teach, world, estimate, dds, logging, start, stop, limits) (value 'rtae')"},
      {"rate: 100\nrate: 200\n", "cell.yaml:2:1: error: field 'rate': given twice (value 'rate')"},
      {"[a]: 1\n", "cell.yaml:1:1: error: a key is a list, expected a name"},
      {"realtime: [1]\n", "cell.yaml:1:11: error: field 'realtime': expected a mapping"},
      {"realtime: {priority: 100}\n",
       "cell.yaml:1:22: error: field 'realtime.priority': out of range 0..99 (value '100')"},
      {"realtime: {priority: -1}\n",
       "cell.yaml:1:22: error: field 'realtime.priority': out of range 0..99 (value "
       "'-1')"},
      {"realtime: {cpu: 1.5}\n", "cell.yaml:1:17: error: field 'realtime.cpu': not an integer (value '1.5')"},
      {"realtime: {mlock: yes}\n",
       "cell.yaml:1:19: error: field 'realtime.mlock': expected true or false (value "
       "'yes')"},
      {"realtime: {watchdog: .inf}\n",
       "cell.yaml:1:22: error: field 'realtime.watchdog': not a finite number "
       "(value '.inf')"},
      {"realtime: {overrun: later}\n",
       "cell.yaml:1:21: error: field 'realtime.overrun': expected one of 'skip', "
       "'immediate' (value 'later')"},
      {"realtime: {ring_capacity: 1}\n",
       "cell.yaml:1:27: error: field 'realtime.ring_capacity': out of range 2..16777216 (value '1')"},
      {"gains: [1]\n", "cell.yaml:1:8: error: field 'gains': expected a mapping NAME: VALUE"},
      {"gains: {a.force_z: 1e300}\n",
       "cell.yaml:1:20: error: field 'gains.a.force_z': out of range [0, 10000] 1/s "
       "(value '1e300')"},
      {"gains: {a.force_z: -1}\n",
       "cell.yaml:1:20: error: field 'gains.a.force_z': out of range [0, 10000] 1/s "
       "(value '-1')"},
      {"gains: {nosuch: 1}\n",
       "cell.yaml:1:9: error: field 'gains.nosuch': task 'rosta' has no output named "
       "'nosuch' (known: a.force_z, a.torque_x, a.torque_y, b.u, b.v, c.u, c.v, d.range, "
       "cart.x_r, cart.y_r, cart.psi_r)"},
      {"teach: {a.z: .nan}\n",
       "cell.yaml:1:14: error: field 'teach.a.z': not a finite number (value '.nan')"},
      {"world: {seed: -1}\n",
       "cell.yaml:1:15: error: field 'world.seed': not an unsigned integer in "
       "0..18446744073709551615 (value '-1')"},
      {"world: {noise: -1}\n",
       "cell.yaml:1:16: error: field 'world.noise': out of range [0, 100] output "
       "tolerances (value '-1')"},
      {"world: {disturbance: 1}\n",
       "cell.yaml:1:22: error: field 'world.disturbance': out of range [0, 0.5] m or "
       "rad (value '1')"},
      {"world: {uncertainty: {workpiece.x: 3}}\n",
       "cell.yaml:1:36: error: field 'world.uncertainty.workpiece.x': out of range [-0.5, 0.5] m or rad "
       "(value "
       "'3')"},
      {"world: {blackouts: {b: 1}}\n", "cell.yaml:1:20: error: field 'world.blackouts': expected a list"},
      {"world: {blackouts: [{measurements: b, from: 2, to: 1}]}\n",
       "cell.yaml:1:52: error: field 'world.blackouts[0].to': before from (2 s) (value '1')"},
      {"world: {blackouts: [{measurements: zz, from: 1, to: 2}]}\n",
       "cell.yaml:1:21: error: field 'world.blackouts[0].measurements': 'zz' matches no measurement of task "
       "'rosta' (measurements: a.force_z, a.torque_x, a.torque_y, b.u, b.v, c.u, c.v, d.range, cart.x_r, "
       "cart.y_r, cart.psi_r)"},
      {"world: {sensor_timing: [{measurements: b, rate: 0}]}\n",
       "cell.yaml:1:49: error: field 'world.sensor_timing[0].rate': out of range (0, 100000] Hz (value '0')"},
      {"world: {sensor_timing: [{measurements: b, rate: 30, latency: 2}]}\n",
       "cell.yaml:1:62: error: field 'world.sensor_timing[0].latency': out of range [0, 1] s (value '2')"},
      {"estimate: nosuch\n",
       "cell.yaml:1:1: error: field 'estimate': estimate names 'nosuch', which is no "
       "uncertainty group or coordinate of task 'rosta' (groups: workpiece, tool, camera, "
       "arm.flange_error, mount)"},
      {"dds: {domain: 233}\n",
       "cell.yaml:1:15: error: field 'dds.domain': out of range 0..232 (value '233')"},
      {"dds: {commands: true}\n",
       "cell.yaml:1:17: error: field 'dds.commands': needs 'enabled: true' (value "
       "'true')"},
      {"dds: {reference_span: 0}\n",
       "cell.yaml:1:23: error: field 'dds.reference_span': out of range (0, 1e+06] "
       "output tolerances (value '0')"},
      {"dds: {diagnostics_period: 1e300}\n",
       "cell.yaml:1:27: error: field 'dds.diagnostics_period': out of range [0.001, 3600] s (value '1e300')"},
      {"dds: {gain_max: .nan}\n",
       "cell.yaml:1:17: error: field 'dds.gain_max': not a finite number (value "
       "'.nan')"},
      {"logging: {out: ''}\n",
       "cell.yaml:1:16: error: field 'logging.out': expected a non-empty string (value '')"},
      {"logging: {progress: -1}\n",
       "cell.yaml:1:21: error: field 'logging.progress': out of range [0, 1e+06] s "
       "(value '-1')"},
      {"start: {confirm: 1}\n",
       "cell.yaml:1:18: error: field 'start.confirm': expected true or false (value '1')"},
      {"stop: {ramp_s: 61}\n",
       "cell.yaml:1:16: error: field 'stop.ramp_s': out of range [0, 60] s (value '61')"},
      {"limits: {joint_velocity: .nan}\n",
       "cell.yaml:1:26: error: field 'limits.joint_velocity': not a finite number (value '.nan')"},
      {"limits: {joint_velocity: 0}\n",
       "cell.yaml:1:26: error: field 'limits.joint_velocity': out of range (0, 100] rad/s (value '0')"},
      {"limits: {wheel_velocity: -5}\n",
       "cell.yaml:1:26: error: field 'limits.wheel_velocity': out of range (0, 100] rad/s (value '-5')"},
      {"limits: {joint_acceleration: 1e300}\n",
       "cell.yaml:1:30: error: field 'limits.joint_acceleration': out of range (0, 100000] rad/s^2 (value "
       "'1e300')"},
      {"limits: {wheel_acceleration: .inf}\n",
       "cell.yaml:1:30: error: field 'limits.wheel_acceleration': not a finite number (value '.inf')"},
      {"limits: {joint_speed: 1}\n",
       "cell.yaml:1:10: error: field 'limits.joint_speed': unknown field (known: joint_velocity, "
       "joint_acceleration, wheel_velocity, wheel_acceleration, actuators) (value 'joint_speed')"},
      {"limits: {actuators: [arm.q1]}\n",
       "cell.yaml:1:21: error: field 'limits.actuators': expected a mapping ACTUATOR: {velocity, "
       "acceleration}"},
      {"limits: {actuators: {arm.q1: {velocity: 200}}}\n",
       "cell.yaml:1:41: error: field 'limits.actuators.arm.q1.velocity': out of range (0, 100] rad/s (value "
       "'200')"},
      {"limits: {actuators: {arm.q1: {}}}\n",
       "cell.yaml:1:30: error: field 'limits.actuators.arm.q1': names neither velocity nor acceleration"},
      {"limits: {actuators: {arm.q1: {jerk: 1}}}\n",
       "cell.yaml:1:31: error: field 'limits.actuators.arm.q1.jerk': unknown field (known: velocity, "
       "acceleration) (value 'jerk')"},
      {"limits: {actuators: {arm.q9: {velocity: 1}}}\n",
       "cell.yaml:1:22: error: field 'limits.actuators.arm.q9': task 'rosta' has no actuator named 'arm.q9' "
       "(known: arm.q1, arm.q2, arm.q3, arm.q4, arm.q5, arm.q6, wheel.left, wheel.right)"},
      {"stop: {quick: true}\n",
       "cell.yaml:1:8: error: field 'stop.quick': unknown field (known: ramp_s, "
       "quick_stop) (value 'quick')"},
  };
  for (const Case& c : cases) EXPECT_EQ(error_of(c.text), c.error) << c.text;
}

TEST(CellConfig, CommandLimits) {
  const CellConfig c = parse_cell_config(
      "limits:\n  joint_velocity: 0.8\n  joint_acceleration: 4\n  wheel_velocity: 3\n"
      "  wheel_acceleration: 9\n  actuators:\n    arm.q2: {velocity: 0.25}\n"
      "    wheel.left: {acceleration: 2}\n",
      "cell.yaml");
  const CommandLimits& l = c.settings.limits;
  EXPECT_EQ(l.joint_velocity, 0.8);
  EXPECT_EQ(l.joint_acceleration, 4);
  EXPECT_EQ(l.wheel_velocity, 3);
  EXPECT_EQ(l.wheel_acceleration, 9);
  ASSERT_EQ(l.actuators.size(), 2u);
  EXPECT_EQ(l.actuators.at("arm.q2").velocity, 0.25);
  EXPECT_EQ(l.actuators.at("arm.q2").acceleration, 0);  // the kind's
  EXPECT_EQ(l.actuators.at("wheel.left").acceleration, 2);
  EXPECT_EQ(check_cell(c.settings, &c).task, "rosta");
}

// A drive's own max_velocity (hal) lowers its actuator's limit in the kernel: the kernel
// scales every command to keep within it instead of the drive clamping one axis alone.
TEST(CellConfig, ADrivesMaxVelocityLowersItsLimit) {
  std::string text =
      "task: rosta\nseconds: 0.5\nrate: 500\nlog_rate: 500\nrealtime: {paced: false}\n"
      "limits: {joint_velocity: 0.5}\nhal:\n  backend: sim\n"
      "  cart: {wheel_radius: 0.1, track: 0.5}\n  drives:\n";
  for (int j = 1; j <= 6; ++j)
    text += "    - {name: joint" + std::to_string(j) + ", coordinate: arm.q" + std::to_string(j) +
            ", node_id: " + std::to_string(j) + (j == 3 ? ", max_velocity: 0.01" : "") + "}\n";
  text +=
      "    - {name: wheel_left, wheel: left, node_id: 7, max_velocity: 5}\n"
      "    - {name: wheel_right, wheel: right, node_id: 8, max_velocity: 5}\n"
      "  sensors: [{name: world, kind: sim}]\n  measurements:\n";
  for (const char* m : {"a.force_z", "a.torque_x", "a.torque_y", "b.u", "b.v", "c.u", "c.v", "d.range"})
    text += std::string("    ") + m + ": {sensor: world, value: " + m + "}\n";
  const CellConfig c = parse_cell_config(text, "cell.yaml");
  const RunResult r = run_simulation(c.settings);
  double q3 = 0, others = 0;
  for (int j = 0; j < 6; ++j)
    for (double v : r.column("cmd." + std::to_string(j)))
      (j == 2 ? q3 : others) = std::max(j == 2 ? q3 : others, std::abs(v));
  EXPECT_LE(q3, 0.01 * (1 + 1e-12));
  EXPECT_GT(q3, 0.0099);   // it binds
  EXPECT_LE(others, 0.5);  // the run's limit for the others
}

TEST(CellConfig, TheFileOverTheBase) {
  RunSettings base;
  base.progress_interval = 1;
  base.seconds = 7;
  const CellConfig c =
      parse_cell_config("rate: 500\nworld: {seed: 18446744073709551615}\n", "cell.yaml", base);
  EXPECT_EQ(c.settings.seconds, 7);  // not in the file: the base's
  EXPECT_EQ(c.settings.rate, 500);
  EXPECT_EQ(c.settings.seed, 18446744073709551615ull);
  EXPECT_EQ(c.settings.progress_interval, 1);
  EXPECT_EQ(c.positions.at("rate"), (std::pair<int, int>{1, 1}));
}

TEST(CellConfig, ACellRuns) {
  CellConfig c = load_cell_config(cells + "/good/inline-hal.yaml");
  const RunResult r = run_simulation(c.settings);
  EXPECT_EQ(r.hardware.config, cells + "/good/inline-hal.yaml");
  EXPECT_EQ(r.cycles, 251);  // 0.5 s at 500 Hz
  EXPECT_EQ(r.rows(), 26u);  // at 50 Hz
}

}  // namespace
