// Eq. (15) of the seed (kernel/include/tasc/differential_drive.hpp): the cart coordinates
// (x_r, y_r, psi_r) are the pose of the world seen from the cart. Integrating an ordinary
// unicycle in the world and converting must give the same trajectory as integrating
// eq. (15) directly; and the RoSta task must use the same convention for its cart frame.
#include <gtest/gtest.h>
#include <rosta/rosta.hpp>
#include <tasc/differential_drive.hpp>
#include <tasc/spatial.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <string>

#include "support/task_test_util.hpp"

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kR = 0.1, kB = 0.5;  // wheel radius and track of the RoSta cart

using WheelSpeeds = std::function<Vector2d(double t)>;  // (qdot_l, qdot_r), rad/s

/// World-frame unicycle: state (x, y, heading).
Vector3d unicycle_rate(const Vector3d& s, const Vector2d& w) {
  const double v = kR * (w[0] + w[1]) / 2, omega = kR * (w[1] - w[0]) / kB;
  return {v * std::cos(s[2]), v * std::sin(s[2]), omega};
}

/// Eq. (15): state (x_r, y_r, psi_r).
Vector3d cart_rate(const Vector3d& c, const Vector2d& w) {
  return tasc::cart_rate_matrix(c[0], c[1], kR, kB) * w;
}

Vector3d rk4_step(const std::function<Vector3d(const Vector3d&, const Vector2d&)>& rate, const Vector3d& s,
                  const WheelSpeeds& wheels, double t, double dt) {
  const Vector2d w0 = wheels(t), wh = wheels(t + dt / 2), w1 = wheels(t + dt);
  const Vector3d k1 = rate(s, w0);
  const Vector3d k2 = rate(s + dt / 2 * k1, wh);
  const Vector3d k3 = rate(s + dt / 2 * k2, wh);
  const Vector3d k4 = rate(s + dt * k3, w1);
  return s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

Vector3d to_cart(const Vector3d& world) {
  return tasc::cart_coordinates_from_world_pose(world[0], world[1], world[2]);
}
Vector3d to_world(const Vector3d& cart) {
  return tasc::world_pose_from_cart_coordinates(cart[0], cart[1], cart[2]);
}

struct Profile {
  const char* name;
  WheelSpeeds wheels;
};

TEST(DifferentialDrive, Eq15AgreesWithAUnicycleIntegratedInTheWorld) {
  const Profile profiles[] = {
      {"straight", [](double) { return Vector2d(2.0, 2.0); }},
      {"spin in place", [](double) { return Vector2d(-1.5, 1.5); }},
      {"constant arc", [](double) { return Vector2d(1.0, 3.0); }},
      {"reverse arc", [](double) { return Vector2d(-2.0, -0.5); }},
      {"wobble", [](double t) { return Vector2d(2 + std::sin(t), 2 + std::cos(1.7 * t)); }},
      {"back and forth",
       [](double t) { return Vector2d(-1 + 3 * std::sin(0.5 * t), 2 * std::cos(0.3 * t)); }},
  };
  const Vector3d starts[] = {{0, 0, 0}, {1.2, -0.7, 2.5}, {-3.0, 0.4, -1.2}, {0.0, -0.15, M_PI / 2}};
  const double dt = 1e-3;
  const int steps = 8000;
  for (const Profile& p : profiles) {
    for (const Vector3d& start : starts) {
      SCOPED_TRACE(std::string(p.name) + " from " + std::to_string(start[0]) + ", " +
                   std::to_string(start[1]) + ", " + std::to_string(start[2]));
      Vector3d world = start, cart = to_cart(start);
      double worst = 0, moved = 0;
      for (int k = 0; k < steps; ++k) {
        const double t = k * dt;
        world = rk4_step(unicycle_rate, world, p.wheels, t, dt);
        cart = rk4_step(cart_rate, cart, p.wheels, t, dt);
        if (k % 100 == 99) {
          worst = std::max(worst, (to_cart(world) - cart).cwiseAbs().maxCoeff());
          moved = std::max(moved, (to_cart(world) - to_cart(start)).cwiseAbs().maxCoeff());
        }
      }
      EXPECT_LT(worst, 1e-9);
      EXPECT_GT(moved, 0.1) << "the profile must actually move the cart";
    }
  }
}

TEST(DifferentialDrive, Eq15MatchesTheClosedFormArc) {
  // Constant wheel speeds: a circle (or line) in the world, exactly.
  const Vector2d w(1.0, 3.0);
  const double v = kR * (w[0] + w[1]) / 2, omega = kR * (w[1] - w[0]) / kB;
  const Vector3d start(0.5, -0.2, 0.3);
  Vector3d cart = to_cart(start);
  const double dt = 1e-3;
  const WheelSpeeds wheels = [&](double) { return w; };
  for (int k = 0; k < 5000; ++k) cart = rk4_step(cart_rate, cart, wheels, k * dt, dt);
  const double t = 5000 * dt, h = start[2] + omega * t;
  const Vector3d exact(start[0] + v / omega * (std::sin(h) - std::sin(start[2])),
                       start[1] - v / omega * (std::cos(h) - std::cos(start[2])), h);
  EXPECT_LT((to_cart(exact) - cart).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(DifferentialDrive, RateMatrixIsTheSeedsEq15) {
  const double x_r = 0.7, y_r = -0.3;
  const Eigen::Matrix<double, 3, 2> M = tasc::cart_rate_matrix(x_r, y_r, kR, kB);
  EXPECT_DOUBLE_EQ(M(0, 0), -kR / 2 - y_r * kR / kB);
  EXPECT_DOUBLE_EQ(M(0, 1), -kR / 2 + y_r * kR / kB);
  EXPECT_DOUBLE_EQ(M(1, 0), x_r * kR / kB);
  EXPECT_DOUBLE_EQ(M(1, 1), -x_r * kR / kB);
  EXPECT_DOUBLE_EQ(M(2, 0), kR / kB);
  EXPECT_DOUBLE_EQ(M(2, 1), -kR / kB);
  // Driving straight ahead, a world point in front of the cart comes closer: x_r' < 0 at the origin.
  const Vector3d straight = tasc::cart_rate_matrix(0.0, 0.0, kR, kB) * Vector2d(1, 1);
  EXPECT_NEAR(straight[0], -kR, 1e-15);
  EXPECT_NEAR(straight[1], 0.0, 1e-15);
  EXPECT_NEAR(straight[2], 0.0, 1e-15);
}

TEST(DifferentialDrive, CartAndWorldCoordinatesRoundTrip) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> pos(-5, 5), ang(-M_PI, M_PI);
  for (int i = 0; i < 10000; ++i) {
    const Vector3d world(pos(rng), pos(rng), ang(rng));
    const Vector3d back = to_world(to_cart(world));
    ASSERT_LT((back - world).cwiseAbs().maxCoeff(), 1e-13);
    const Vector3d cart(pos(rng), pos(rng), ang(rng));
    ASSERT_LT((to_cart(to_world(cart)) - cart).cwiseAbs().maxCoeff(), 1e-13);

    // (x_r, y_r, psi_r) is the planar part of T_r_w = inv(T_w_r).
    const tasc::Pose<double> T_w_r = tasc::pose_from_xyzrpy(world[0], world[1], 0.0, 0.0, 0.0, world[2]);
    const tasc::Pose<double> T_r_w = T_w_r.inverse();
    const Vector3d c = to_cart(world);
    ASSERT_NEAR(T_r_w.p[0], c[0], 1e-13);
    ASSERT_NEAR(T_r_w.p[1], c[1], 1e-13);
    ASSERT_NEAR(tasc::test::angle_difference(std::atan2(T_r_w.R(1, 0), T_r_w.R(0, 0)), c[2]), 0.0, 1e-13);
  }
}

TEST(DifferentialDrive, CartTemplateFrameIsTheInverseOfTheWorldPose) {
  // diff_drive_cart.yaml: pose of r in the world = inv(Trans(x_r, y_r, 0) Rz(psi_r)).
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> pos(-5, 5), ang(-M_PI, M_PI);
  for (int i = 0; i < 1000; ++i) {
    const Vector3d cart(pos(rng), pos(rng), ang(rng));
    tasc::Pose<double> T_r_w;
    T_r_w.translate_axis(0, cart[0]);
    T_r_w.translate_axis(1, cart[1]);
    T_r_w.rotate_z(cart[2]);
    const tasc::Pose<double> T_w_r = T_r_w.inverse();
    const Vector3d world = to_world(cart);
    ASSERT_NEAR(T_w_r.p[0], world[0], 1e-12);
    ASSERT_NEAR(T_w_r.p[1], world[1], 1e-12);
    ASSERT_NEAR(tasc::test::angle_difference(std::atan2(T_w_r.R(1, 0), T_w_r.R(0, 0)), world[2]), 0.0, 1e-13);
  }
}

const tasc::ParameterInfo* find_parameter(const char* name) {
  for (const auto& p : tasc::tasks::rosta::Task::info().parameters)
    if (std::strcmp(p.name, name) == 0) return &p;
  return nullptr;
}

TEST(RostaCart, DriveInfoPointsAtTheCartCoordinates) {
  using Task = tasc::tasks::rosta::Task;
  const tasc::TaskInfo& info = Task::info();
  ASSERT_TRUE(info.drive.present);
  EXPECT_EQ(info.drive.x, Task::RobotIndex::cart_x_r);
  EXPECT_EQ(info.drive.y, Task::RobotIndex::cart_y_r);
  EXPECT_EQ(info.drive.psi, Task::RobotIndex::cart_psi_r);
  EXPECT_STREQ(info.robot[static_cast<size_t>(info.drive.x)].name, "cart.x_r");
  EXPECT_STREQ(info.robot[static_cast<size_t>(info.drive.y)].name, "cart.y_r");
  EXPECT_STREQ(info.robot[static_cast<size_t>(info.drive.psi)].name, "cart.psi_r");
  const tasc::ParameterInfo* radius = find_parameter(info.drive.radius_param);
  const tasc::ParameterInfo* track = find_parameter(info.drive.track_param);
  ASSERT_NE(radius, nullptr) << info.drive.radius_param;
  ASSERT_NE(track, nullptr) << info.drive.track_param;
  EXPECT_STREQ(radius->name, "cart.wheel_radius");
  EXPECT_STREQ(track->name, "cart.track");
  EXPECT_TRUE(radius->tunable);
  EXPECT_TRUE(track->tunable);
  const Task::VectorP P = Task::default_parameters();
  EXPECT_EQ(P[radius->index], kR);
  EXPECT_EQ(P[track->index], kB);
}

/// Moves the whole RoSta scene (cart with the arm on it, and the workpiece) by one planar
/// rigid motion of the world. The cart is moved through the eq. (15) conversion functions,
/// the workpiece through its calibration coordinates. If the task's cart frame uses the
/// same convention as differential_drive.hpp, every relative pose and so chi_f is unchanged.
struct MovedScene {
  tasc::tasks::rosta::Task::VectorQ q;
  tasc::tasks::rosta::Task::VectorU u;
};

MovedScene move_scene(const tasc::tasks::rosta::Task::VectorQ& q, const tasc::tasks::rosta::Task::VectorU& u,
                      double alpha, double gx, double gy, bool convention_of_header) {
  using Task = tasc::tasks::rosta::Task;
  using Q = Task::RobotIndex;
  using U = Task::UncertaintyIndex;
  const tasc::Pose<double> G = tasc::pose_from_xyzrpy(gx, gy, 0.0, 0.0, 0.0, alpha);
  MovedScene out{q, u};

  const Vector3d cart(q[Q::cart_x_r], q[Q::cart_y_r], q[Q::cart_psi_r]);
  // World pose of the cart: the header's convention, or (wrongly) the coordinates themselves.
  const Vector3d world = convention_of_header ? to_world(cart) : cart;
  const Vector3d moved(gx + std::cos(alpha) * world[0] - std::sin(alpha) * world[1],
                       gy + std::sin(alpha) * world[0] + std::cos(alpha) * world[1], world[2] + alpha);
  const Vector3d c = convention_of_header ? to_cart(moved) : moved;
  out.q[Q::cart_x_r] = c[0];
  out.q[Q::cart_y_r] = c[1];
  out.q[Q::cart_psi_r] = c[2];

  // rosta.yaml: T_w_o1 = Trans(-1, 0, 1) * inv(rpy(workpiece)).
  const tasc::Pose<double> base = tasc::pose_from_xyzrpy(-1.0, 0.0, 1.0, 0.0, 0.0, 0.0);
  const tasc::Pose<double> error =
      tasc::pose_from_xyzrpy(u[U::workpiece_x], u[U::workpiece_y], u[U::workpiece_z], u[U::workpiece_roll],
                             u[U::workpiece_pitch], u[U::workpiece_yaw]);
  const tasc::Pose<double> T_w_o1 = base * error.inverse();
  const tasc::Pose<double> new_error = (G * T_w_o1).inverse() * base;
  const tasc::Vector6<double> chi = tasc::xyzrpy_from_pose(new_error);
  out.u[U::workpiece_x] = chi[tasc::kX];
  out.u[U::workpiece_y] = chi[tasc::kY];
  out.u[U::workpiece_z] = chi[tasc::kZ];
  out.u[U::workpiece_roll] = chi[tasc::kRoll];
  out.u[U::workpiece_pitch] = chi[tasc::kPitch];
  out.u[U::workpiece_yaw] = chi[tasc::kYaw];
  return out;
}

TEST(RostaCart, TaskCartFrameFollowsTheEq15Convention) {
  using Task = tasc::tasks::rosta::Task;
  std::mt19937_64 rng(33);
  std::uniform_real_distribution<double> unit(-1, 1);
  const Task::VectorP P = Task::default_parameters();
  for (int i = 0; i < 200; ++i) {
    const Task::VectorQ q = tasc::test::perturbed(tasc::test::nominal_q<Task>(), 0.05, rng);
    const Task::VectorU u = tasc::test::perturbed(tasc::test::nominal_u<Task>(), 0.01, rng);
    Task::VectorF f = tasc::test::nominal_f<Task>();
    ASSERT_TRUE(Task::features_direct(P, q, u, f));

    const double alpha = 0.5 * unit(rng), gx = unit(rng), gy = unit(rng);
    const MovedScene moved = move_scene(q, u, alpha, gx, gy, true);
    Task::VectorF g = f;
    ASSERT_TRUE(Task::features_direct(P, moved.q, moved.u, g));
    for (int k = 0; k < Task::nf; ++k)
      ASSERT_NEAR(tasc::test::angle_difference(g[k], f[k]), 0.0, 1e-11)
          << Task::info().feature[static_cast<size_t>(k)].name;
    Task::VectorL l;
    Task::loop_constraints(P, moved.q, f, moved.u, l);
    ASSERT_LT(tasc::test::max_abs(l), 1e-11) << "the old chi_f still closes the moved loops";

    // Treating (x_r, y_r, psi_r) as the cart's world pose instead breaks the scene apart.
    const MovedScene wrong = move_scene(q, u, alpha, gx, gy, false);
    Task::VectorF h = f;
    ASSERT_TRUE(Task::features_direct(P, wrong.q, wrong.u, h));
    EXPECT_GT((h - f).cwiseAbs().maxCoeff(), 1e-3);
  }
}

}  // namespace
