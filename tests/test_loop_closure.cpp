// The study's compute_feat_coord: Task::features_direct resolves chi_f from the true
// chain without iteration. The loops must then be closed (l = 0), Newton on the exact
// L_f blocks must come back to the same chi_f, and at the aligned nominal configuration of
// RoSta the outputs must be what the geometry of rosta.yaml says.
#include <gtest/gtest.h>
#include <rosta/rosta.hpp>
#include <tripod_laser/tripod_laser.hpp>

#include <Eigen/LU>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "support/task_test_util.hpp"

namespace {

using tasc::test::max_abs;

template <class Task>
void expect_direct_features_close_every_loop(std::uint64_t seed) {
  SCOPED_TRACE(Task::name);
  std::mt19937_64 rng(seed);
  const typename Task::VectorP P = Task::default_parameters();
  double worst = 0;
  for (int point = 0; point < 2000; ++point) {
    const typename Task::VectorQ q = tasc::test::perturbed(tasc::test::nominal_q<Task>(), 0.05, rng);
    const typename Task::VectorU u = tasc::test::perturbed(tasc::test::nominal_u<Task>(), 0.01, rng);
    typename Task::VectorF f = tasc::test::nominal_f<Task>();
    ASSERT_TRUE(Task::features_direct(P, q, u, f)) << "point " << point;
    ASSERT_TRUE(f.allFinite());
    typename Task::VectorL l;
    Task::loop_constraints(P, q, f, u, l);
    worst = std::max(worst, max_abs(l));
    ASSERT_LE(max_abs(l), 1e-12) << "point " << point << ", l = " << l.transpose();
  }
  std::printf("%s: max |l| after features_direct over 2000 points: %.2e\n", Task::name, worst);
  // A configuration away from the closed loop does not satisfy it: the check has teeth.
  typename Task::VectorF f = tasc::test::nominal_f<Task>();
  ASSERT_TRUE(Task::features_direct(P, tasc::test::nominal_q<Task>(), tasc::test::nominal_u<Task>(), f));
  f[0] += 1e-6;
  typename Task::VectorL l;
  Task::loop_constraints(P, tasc::test::nominal_q<Task>(), f, tasc::test::nominal_u<Task>(), l);
  EXPECT_GT(max_abs(l), 1e-8);
}

TEST(LoopClosure, RostaDirectFeaturesCloseTheLoops) {
  expect_direct_features_close_every_loop<tasc::tasks::rosta::Task>(21);
}
TEST(LoopClosure, TripodLaserDirectFeaturesCloseTheLoops) {
  expect_direct_features_close_every_loop<tasc::tasks::tripod_laser::Task>(22);
}

/// Newton per loop block on the exact L_f, from a perturbed start, back to features_direct's chi_f.
template <class Task>
void expect_newton_returns_to_direct_solution(std::uint64_t seed) {
  SCOPED_TRACE(Task::name);
  std::mt19937_64 rng(seed);
  const typename Task::VectorP P = Task::default_parameters();
  for (int point = 0; point < 200; ++point) {
    const typename Task::VectorQ q = tasc::test::perturbed(tasc::test::nominal_q<Task>(), 0.05, rng);
    const typename Task::VectorU u = tasc::test::perturbed(tasc::test::nominal_u<Task>(), 0.01, rng);
    typename Task::VectorF direct = tasc::test::nominal_f<Task>();
    ASSERT_TRUE(Task::features_direct(P, q, u, direct));
    typename Task::VectorF f = tasc::test::perturbed(direct, 0.02, rng);
    typename Task::VectorL l;
    typename Task::FeatureBlocks Lf;
    int iterations = 0;
    for (; iterations < 20; ++iterations) {
      Task::feature_jacobians(P, q, f, u, l, Lf);
      if (max_abs(l) <= 1e-12) break;
      for (int b = 0; b < Task::nloops; ++b)
        f.template segment<6>(6 * b) -=
            Lf[static_cast<size_t>(b)].partialPivLu().solve(l.template segment<6>(6 * b));
    }
    ASSERT_LT(iterations, 10) << "Newton did not converge quadratically, |l| = " << max_abs(l);
    for (int i = 0; i < Task::nf; ++i)
      ASSERT_NEAR(tasc::test::angle_difference(f[i], direct[i]), 0.0, 1e-10)
          << Task::info().feature[static_cast<size_t>(i)].name;
  }
}

TEST(LoopClosure, RostaNewtonOnExactFeatureJacobianFindsTheDirectSolution) {
  expect_newton_returns_to_direct_solution<tasc::tasks::rosta::Task>(23);
}
TEST(LoopClosure, TripodLaserNewtonOnExactFeatureJacobianFindsTheDirectSolution) {
  expect_newton_returns_to_direct_solution<tasc::tasks::tripod_laser::Task>(24);
}

double parameter(const char* name) {
  for (const auto& p : tasc::tasks::rosta::Task::info().parameters)
    if (std::strcmp(p.name, name) == 0) return p.value;
  ADD_FAILURE() << "rosta has no parameter " << name;
  return NAN;
}

TEST(LoopClosure, RostaNominalConfigurationIsTheAlignedOne) {
  using Task = tasc::tasks::rosta::Task;
  using F = Task::FeatureIndex;
  using Y = Task::OutputIndex;
  const Task::VectorP P = Task::default_parameters();
  const Task::VectorQ q = tasc::test::nominal_q<Task>();
  const Task::VectorU u = Task::VectorU::Zero();
  ASSERT_EQ(tasc::test::nominal_u<Task>(), u);
  Task::VectorF f = tasc::test::nominal_f<Task>();
  ASSERT_TRUE(Task::features_direct(P, q, u, f));

  // Geometry of rosta.yaml: the tool's TCP on f1a, the camera camera_height above the
  // surface and camera_offset beside the TCP, both holes 0.1 either side and 0.001 above the
  // surface, the laser on the flange axis, tool_length above the surface.
  const double tool_length = parameter("tool_length"), camera_height = parameter("camera_height"),
               camera_offset = parameter("camera_offset");
  EXPECT_EQ(tool_length, 0.3);
  EXPECT_EQ(camera_height, 0.25);
  EXPECT_EQ(camera_offset, -0.1);
  const double hole_z = 0.001, hole_y = 0.1;
  const double depth = camera_height - hole_z;  // 0.249: hole in front of the camera

  // Nominal joint angles are given to 11 digits; the alignment holds to that precision.
  const double tol = 1e-9;
  Task::VectorY y;
  Task::outputs(P, q, f, y);
  EXPECT_NEAR(y[Y::a_force_z], 0.0, 2000 * tol);
  EXPECT_NEAR(y[Y::a_torque_x], 0.0, 20 * tol);
  EXPECT_NEAR(y[Y::a_torque_y], 0.0, 20 * tol);
  EXPECT_NEAR(y[Y::b_u], 0.0, tol);
  EXPECT_NEAR(y[Y::b_v], hole_y / depth, tol);  // 0.4016...
  EXPECT_NEAR(y[Y::c_u], 0.0, tol);
  EXPECT_NEAR(y[Y::c_v], -hole_y / depth, tol);
  EXPECT_NEAR(y[Y::b_v], 0.1 / 0.249, tol);
  EXPECT_NEAR(y[Y::b_v], 0.40160642570281124, tol);
  EXPECT_NEAR(y[Y::d_range], tool_length, tol);
  // Eq. (14): the cart outputs are its coordinates.
  EXPECT_EQ(y[Y::cart_x_r], q[Task::RobotIndex::cart_x_r]);
  EXPECT_EQ(y[Y::cart_y_r], q[Task::RobotIndex::cart_y_r]);
  EXPECT_EQ(y[Y::cart_psi_r], q[Task::RobotIndex::cart_psi_r]);
  Task::VectorZ z;
  Task::measurements(P, q, f, z);
  EXPECT_EQ(z, y) << "the seed's measurements equal its outputs";

  // The feature coordinates themselves.
  for (int i = F::a_yaw; i <= F::a_z; ++i) EXPECT_NEAR(f[i], 0.0, tol) << "feature a is aligned";
  for (int i : {F::b_yaw, F::b_pitch, F::b_roll, F::c_yaw, F::c_pitch, F::c_roll})
    EXPECT_NEAR(f[i], 0.0, tol) << "hole frames are oriented like the camera";
  EXPECT_NEAR(f[F::b_x], 0.0, tol);
  EXPECT_NEAR(f[F::b_y], hole_y, tol);  // the hole frame's y is flipped by Rx(pi)
  EXPECT_NEAR(f[F::b_z], depth, tol);
  EXPECT_NEAR(f[F::c_x], 0.0, tol);
  EXPECT_NEAR(f[F::c_y], -hole_y, tol);
  EXPECT_NEAR(f[F::c_z], depth, tol);
  // The beam hits the workpiece below the flange: at f1a = (0.2, 0) in o1, the flange
  // pointing down (roll pi between the surface and the beam frames).
  EXPECT_NEAR(f[F::d_x], 0.2, tol);
  EXPECT_NEAR(f[F::d_y], 0.0, tol);
  EXPECT_NEAR(f[F::d_yaw], 0.0, tol);
  EXPECT_NEAR(f[F::d_pitch], 0.0, tol);
  EXPECT_NEAR(tasc::test::angle_difference(f[F::d_roll], M_PI), 0.0, tol);
  EXPECT_NEAR(f[F::d_z], tool_length, tol);

  // A calibration error of the workpiece height shows up in the force and the range.
  Task::VectorU lifted = u;
  lifted[Task::UncertaintyIndex::workpiece_z] = 0.002;  // true o1 is 2 mm lower: T = Trans * inv(rpy(u))
  Task::VectorF g = f;
  ASSERT_TRUE(Task::features_direct(P, q, lifted, g));
  Task::VectorY yl;
  Task::outputs(P, q, g, yl);
  EXPECT_NEAR(yl[Y::d_range], tool_length + 0.002, 1e-9);
  EXPECT_NEAR(yl[Y::a_force_z], P[Task::ParameterIndex::a_kz] * 0.002, 1e-6);
}

}  // namespace
