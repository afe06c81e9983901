// The simulated backend: ideal velocity drives, and a cart whose world pose (wheel
// odometry, exact arcs) agrees with the seed's eq. (15) in cart coordinates.
#include <gtest/gtest.h>
#include <tasc/differential_drive.hpp>
#include <tasc/hal/sim_backend.hpp>
#include <tasc/hal/simulated_robot.hpp>

#include <cmath>

namespace {

using tasc::hal::SimulatedRobot;
using tasc::hal::SimulatedRobotConfig;

TEST(SimulatedRobot, IdealVelocityDrives) {
  SimulatedRobot r({.joints = 3, .cart = false, .wheel_radius = 0.1, .track = 0.5});
  ASSERT_EQ(r.drive_count(), 3);
  const double v[3] = {0.5, -1.0, 0.0};
  r.write(v);
  for (int k = 0; k < 1000; ++k) r.advance(1e-3);
  EXPECT_NEAR(r.drive(0).position, 0.5, 1e-12);
  EXPECT_NEAR(r.drive(1).position, -1.0, 1e-12);
  EXPECT_EQ(r.drive(1).velocity, -1.0);
  EXPECT_TRUE(r.drive(0).valid);
  EXPECT_NEAR(r.time(), 1.0, 1e-12);
}

TEST(SimulatedRobot, NonFiniteCommandsAreNotIntegrated) {
  SimulatedRobot r({.joints = 2, .cart = false, .wheel_radius = 0.1, .track = 0.5});
  const double v[2] = {std::nan(""), 1.0};
  r.write(v);
  r.advance(0.1);
  EXPECT_EQ(r.drive(0).position, 0.0);
  EXPECT_NEAR(r.drive(1).position, 0.1, 1e-15);
}

TEST(SimulatedRobot, BadConfigurationIsAnError) {
  EXPECT_THROW(SimulatedRobot({.joints = 20, .cart = false, .wheel_radius = 0.1, .track = 0.5}),
               std::invalid_argument);
  EXPECT_THROW(SimulatedRobot({.joints = 1, .cart = true, .wheel_radius = 0.0, .track = 0.5}),
               std::invalid_argument);
  SimulatedRobot r({.joints = 1, .cart = false, .wheel_radius = 0.1, .track = 0.5});
  EXPECT_THROW(r.drive(5), std::out_of_range);
}

TEST(SimBackend, CartOdometryAgreesWithEq15) {
  // The cart's world pose comes from the wheel angles by the odometry every backend uses;
  // the kernel's model is eq. (15) in the cart's coordinates (x_r, y_r, psi_r) = pose of
  // the world seen from the cart. Integrate eq. (15) alongside with small Euler steps and
  // compare.
  const double R = 0.1, B = 0.5;
  tasc::hal::SimBackend r(SimulatedRobotConfig{.joints = 0, .cart = true, .wheel_radius = R, .track = B});
  ASSERT_TRUE(r.configure() && r.activate());
  ASSERT_TRUE(r.read(0));
  ASSERT_TRUE(r.set_cart_pose(-1.6, 0.2, 0.3, 0));
  Eigen::Vector3d c = tasc::cart_coordinates_from_world_pose(-1.6, 0.2, 0.3);
  const double dt = 1e-4;
  for (int k = 0; k < 40000; ++k) {  // 4 s of changing wheel speeds, turning both ways
    const double t = k * dt;
    const double wheels[2] = {2.0 + std::sin(t), 1.0 + 2.0 * std::cos(1.3 * t)};
    ASSERT_TRUE(r.write(std::int64_t{k} * 100'000, wheels));
    ASSERT_TRUE(r.read((std::int64_t{k} + 1) * 100'000));
    const Eigen::Vector2d qd(wheels[0], wheels[1]);
    // midpoint step of eq. (15)
    const Eigen::Vector3d k1 = tasc::cart_rate_matrix(c[0], c[1], R, B) * qd;
    const Eigen::Vector3d mid = c + 0.5 * dt * k1;
    c += dt * (tasc::cart_rate_matrix(mid[0], mid[1], R, B) * qd);
  }
  const auto p = r.cart_pose();
  ASSERT_TRUE(p.valid);
  EXPECT_EQ(p.stamp_ns, 40000LL * 100'000);
  const Eigen::Vector3d from_backend = tasc::cart_coordinates_from_world_pose(p.x, p.y, p.heading);
  EXPECT_NEAR(from_backend[0], c[0], 1e-6);
  EXPECT_NEAR(from_backend[1], c[1], 1e-6);
  EXPECT_NEAR(from_backend[2], c[2], 1e-9);
  // It really moved and turned.
  EXPECT_GT(std::hypot(p.x + 1.6, p.y - 0.2), 0.5);
  // Sign convention: right wheel faster turns the cart counter-clockwise (omega > 0).
  tasc::hal::SimBackend s(SimulatedRobotConfig{.joints = 0, .cart = true, .wheel_radius = R, .track = B});
  ASSERT_TRUE(s.configure() && s.activate() && s.read(0) && s.set_cart_pose(0, 0, 0, 0));
  const double turn_left[2] = {0.0, 1.0};
  ASSERT_TRUE(s.write(0, turn_left));
  ASSERT_TRUE(s.read(100'000'000));
  EXPECT_GT(s.cart_pose().heading, 0.0);
}

}  // namespace
