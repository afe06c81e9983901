// The RobotHardware lifecycle on both backends: sim (SimulatedRobot) and socketcan (the
// CANopen master, here over an in-memory bus with a simulated clock): configure,
// activate, read/write, error on a fault and the explicit way out of it.
#include <gtest/gtest.h>
#include <tasc/hal/canopen/simulated_drive.hpp>
#include <tasc/hal/canopen_backend.hpp>
#include <tasc/hal/sim_backend.hpp>
#include <tasc/hal/socketcan_bus.hpp>

#include <cmath>
#include <vector>

namespace {
using namespace tasc::hal;

HalConfig example(const char* name) {
  return load_hal_config(std::string(TASC_SOURCE_DIR) + "/hal/config/" + name);
}

TEST(SimBackend, LifecycleAndMotion) {
  SimBackend hw(example("sim.yaml"));
  EXPECT_EQ(hw.drive_count(), 8);
  EXPECT_FALSE(hw.read(0));     // not active yet
  EXPECT_FALSE(hw.activate());  // not configured yet
  ASSERT_TRUE(hw.configure());
  ASSERT_TRUE(hw.activate());
  EXPECT_EQ(hw.state(), LifecycleState::active);
  std::vector<double> v(8, 0.5);
  for (int k = 0; k <= 1000; ++k) {
    ASSERT_TRUE(hw.read(k * 1'000'000));
    ASSERT_TRUE(hw.write(k * 1'000'000, v));
  }
  EXPECT_NEAR(hw.drive(0).position, 0.5, 1e-9);
  EXPECT_EQ(hw.drive(0).state, DriveState::enabled);
  EXPECT_TRUE(hw.cart_pose().valid);
  EXPECT_GT(hw.cart_pose().x, 0.04);     // both wheels forward
  EXPECT_EQ(hw.measurement_count(), 0);  // no source injected: hal computes no measurement itself
  ASSERT_TRUE(hw.deactivate());
  EXPECT_EQ(hw.state(), LifecycleState::inactive);
}

TEST(SimBackend, NanCommandIsAFaultAndZero) {
  SimBackend hw(example("sim.yaml"));
  ASSERT_TRUE(hw.configure() && hw.activate());
  std::vector<double> v(8, 1.0);
  v[3] = std::nan("");
  ASSERT_TRUE(hw.read(0));
  EXPECT_FALSE(hw.write(0, v));
  EXPECT_EQ(hw.state(), LifecycleState::error);
  EXPECT_TRUE(hw.fault().active);
  EXPECT_NE(hw.fault().text().find("non-finite"), std::string::npos);
  hw.read(1'000'000'000);
  EXPECT_EQ(hw.drive(0).position, 0.0);  // nothing moved, not even the finite ones
  EXPECT_FALSE(hw.activate());           // no way back but recover()
  ASSERT_TRUE(hw.recover());
  EXPECT_EQ(hw.state(), LifecycleState::unconfigured);
  EXPECT_TRUE(hw.configure() && hw.activate());
}

TEST(SimBackend, KeepsSimulatedRobotApi) {
  SimBackend hw(SimulatedRobotConfig{.joints = 2, .cart = false, .wheel_radius = 0.1, .track = 0.5});
  hw.robot().set_joint_position(1, 0.25);
  EXPECT_EQ(hw.drive(1).position, 0.25);
  EXPECT_FALSE(hw.cart_pose().valid);
}

using DriveClock = canopen::DriveSetClock;

TEST(CanopenBackend, LifecycleFaultAndRecovery) {
  const HalConfig c = example("socketcan.yaml");
  canopen::InMemoryCanNetwork net(2);
  canopen::SimulatedDriveSet drives(c, net.endpoint(1));
  DriveClock clock(drives);
  drives.power_on(clock.now);
  CanopenBackend hw(c, net.endpoint(0), clock);
  ASSERT_TRUE(hw.configure()) << hw.fault().text();
  ASSERT_TRUE(hw.activate()) << hw.fault().text();
  for (int i = 0; i < 8; ++i) EXPECT_EQ(hw.drive(i).state, DriveState::enabled);
  std::vector<double> v(8, 0.2);
  const auto period = static_cast<std::int64_t>(c.canopen.sync_period_s * 1e9);
  for (int k = 0; k < 100; ++k) {
    clock.sleep_ns(period);
    ASSERT_TRUE(hw.read(clock.now));
    ASSERT_TRUE(hw.write(clock.now, v));
  }
  EXPECT_NEAR(hw.drive(1).position, 0.2 * 100 * 0.002, 3e-3);
  EXPECT_TRUE(hw.drive(1).valid);

  drives.by_node(2)->raise_fault(0x7121, clock.now, net.endpoint(1));
  clock.sleep_ns(period);
  EXPECT_FALSE(hw.read(clock.now));
  EXPECT_EQ(hw.state(), LifecycleState::error);
  EXPECT_EQ(hw.fault().drive, 1);
  EXPECT_EQ(hw.fault().code, 0x7121u);
  EXPECT_NE(hw.fault().text().find("node 2, code 0x7121"), std::string::npos) << hw.fault().text();
  EXPECT_FALSE(hw.write(clock.now, v));  // still sent: quick stop
  EXPECT_EQ(hw.master().last_controlword(0), canopen::kCwQuickStop);
  clock.sleep_ns(period);
  EXPECT_EQ(hw.drive(1).state, DriveState::fault);
  EXPECT_FALSE(hw.activate());

  ASSERT_TRUE(hw.recover());
  ASSERT_TRUE(hw.configure()) << hw.fault().text();
  ASSERT_TRUE(hw.activate()) << hw.fault().text();
  for (int i = 0; i < 8; ++i) EXPECT_EQ(drives.drive(i).state(), canopen::Cia402State::operation_enabled);
}

TEST(CanopenBackend, ConfigureFailsWithoutDrives) {
  const HalConfig c = example("socketcan.yaml");
  canopen::InMemoryCanNetwork net(2);
  canopen::SimulatedDriveSet nobody(c, net.endpoint(1));
  DriveClock clock(nobody);  // never powered on: no SDO server answers... but the set still receives
  CanopenBackend hw(c, net.endpoint(0), clock);
  net.set_disconnected(true);
  EXPECT_FALSE(hw.configure());
  EXPECT_EQ(hw.state(), LifecycleState::error);
  EXPECT_NE(hw.fault().text().find("SDO failed"), std::string::npos) << hw.fault().text();
}

TEST(SocketCanBus, FailsLoudlyWhereThereIsNoCan) {
  // On a host without CAN support (or without the interface) the error names the cause.
  try {
    SocketCanBus bus("tascnone0");
    FAIL() << "opened a CAN interface that does not exist";
  } catch (const std::system_error& e) {
    const std::string w = e.what();
    EXPECT_TRUE(w.find("CAN support") != std::string::npos || w.find("tascnone0") != std::string::npos) << w;
  }
}

}  // namespace
