// The kernel's parts one by one: chi_f resolution, the estimator, references, limits.
#include <gtest/gtest.h>
#include <tasc/command_limiter.hpp>
#include <tasc/differential_drive.hpp>
#include <tasc/feature_resolver.hpp>
#include <tasc/reference_generator.hpp>
#include <tasc/task_controller.hpp>

#include <cmath>
#include <random>

#include "kernel_fixture.hpp"

namespace {

using namespace tasc;
using namespace tasc::test;

TEST(FeatureResolver, ConvergesFromAPerturbedWarmStartAndClosesTheLoops) {
  RostaScene scene;
  Rosta::VectorF exact;
  ASSERT_TRUE(Rosta::features_direct(scene.P, scene.q, scene.u, exact));
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> d(-0.05, 0.05);
  FeatureResolver<Rosta> r;
  for (int trial = 0; trial < 50; ++trial) {
    Rosta::VectorF f = exact;
    for (int i = 0; i < Rosta::nf; ++i) f[i] += d(rng);
    const auto res = r.resolve(scene.P, scene.q, scene.u, f);
    ASSERT_TRUE(res.converged) << "residual " << res.residual;
    EXPECT_LE(res.residual, 1e-10);
    EXPECT_LE(res.iterations, 8);
    // Same solution as the direct one (angles modulo 2 pi).
    for (int i = 0; i < Rosta::nf; ++i)
      EXPECT_NEAR(std::remainder(f[i] - exact[i], 2 * M_PI), 0.0, 1e-8) << i;
    Rosta::VectorL l;
    Rosta::loop_constraints(scene.P, scene.q, f, scene.u, l);
    EXPECT_LE(l.cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(FeatureResolver, WarmStartAtTheSolutionTakesNoIteration) {
  RostaScene scene;
  Rosta::VectorF f;
  ASSERT_TRUE(Rosta::features_direct(scene.P, scene.q, scene.u, f));
  FeatureResolver<Rosta> r;
  const auto res = r.resolve(scene.P, scene.q, scene.u, f);
  EXPECT_TRUE(res.converged);
  EXPECT_EQ(res.iterations, 0);
}

TEST(FeatureResolver, BoundedIterationsReportFailure) {
  RostaScene scene;
  ResolutionSettings s;
  s.max_iterations = 2;
  FeatureResolver<Rosta> r(s);
  Rosta::VectorF f = Rosta::VectorF::Zero();  // far from the solution (z of the camera is 0.25)
  const auto res = r.resolve(scene.P, scene.q, scene.u, f);
  EXPECT_FALSE(res.converged);
  EXPECT_EQ(res.iterations, 2);
  EXPECT_GT(res.residual, s.tolerance);
}

TEST(ReducedOrderEstimator, RejectsBadSubsets) {
  ReducedOrderEstimator<Rosta> e;
  const int repeated[] = {0, 0};
  EXPECT_FALSE(e.configure(repeated, {}));
  EXPECT_EQ(e.size(), 0);
  const int outside[] = {30};
  EXPECT_FALSE(e.configure(outside, {}));
  const int ok[] = {0, 5, 29};
  EXPECT_TRUE(e.configure(ok, {}));
  EXPECT_EQ(e.size(), 3);
}

TEST(ReducedOrderEstimator, ConvergesToAConstantWorkpieceDisplacementAtAFixedPose) {
  // The robot holds still at the taught pose; the true workpiece is displaced. Kernel
  // cycles with the estimator must find the displacement from the measurements alone.
  RostaScene scene(0.0);
  Rosta::VectorU u_true = scene.u;
  const double shift[6] = {0.01, -0.008, 0.006, 0.004, -0.003, 0.002};
  for (int k = 0; k < 6; ++k) u_true[k] += shift[k];
  sim::SimulatedSensors<Rosta> sensors(scene.P, u_true, Rosta::VectorZ::Zero(), 1);
  RostaKernel::Inputs in;
  in.q = scene.q;
  ASSERT_TRUE(sensors.measure(scene.q, in.z, in.valid));
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(in.valid[static_cast<size_t>(i)]) << i;
  auto kernel = scene.make_kernel(true);
  RostaKernel::VectorA cmd;
  for (int k = 0; k < 200; ++k) ASSERT_EQ(kernel.step(in, 1e-3, cmd).faults, 0u);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(kernel.uncertainty_estimate()[k], u_true[k], 1e-6) << k;
  // Unselected chi_u stay at their nominal values.
  for (int k = 6; k < Rosta::nu; ++k) EXPECT_EQ(kernel.uncertainty_estimate()[k], scene.u[k]) << k;
  // chi_f was re-resolved with the estimate: l(chi_q, chi_f_hat, chi_u_hat) = 0.
  Rosta::VectorL l;
  Rosta::loop_constraints(scene.P, scene.q, kernel.feature_estimate(), kernel.uncertainty_estimate(), l);
  EXPECT_LE(l.cwiseAbs().maxCoeff(), 1e-9);
  // And the model now predicts what the sensors see.
  Rosta::VectorZ z_model;
  Rosta::measurements(scene.P, scene.q, kernel.feature_estimate(), z_model);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(z_model[i], in.z[i], 1e-6) << i;
}

TEST(ReducedOrderEstimator, GatesAnOutlierOnceConfident) {
  RostaScene scene(0.0);
  auto kernel = scene.make_kernel(true);
  RostaKernel::VectorA cmd;
  for (int k = 0; k < 200; ++k) ASSERT_EQ(kernel.step(scene.in, 1e-3, cmd).faults, 0u);
  const Rosta::VectorU before = kernel.uncertainty_estimate();
  RostaKernel::Inputs in = scene.in;
  in.z[3] += 0.05;  // an image coordinate jump far beyond what the estimate allows
  const auto r = kernel.step(in, 1e-3, cmd);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_GE(r.estimator.rejected, 1);
  EXPECT_GT(r.estimator.max_normalized_innovation, 6.0);
  EXPECT_LT((kernel.uncertainty_estimate() - before).cwiseAbs().maxCoeff(), 1e-4)
      << "the outlier moved the estimate";
}

TEST(ReferenceGenerator, RespectsRateAndAccelerationBoundsAndArrives) {
  ReferenceGenerator<2> g;
  g.reset(Eigen::Vector2d(0, 1));
  g.set_target(Eigen::Vector2d(1, -1));
  g.set_limits(Eigen::Vector2d(0.5, 2.0), Eigen::Vector2d(1.0, 4.0));
  const double dt = 1e-3;
  Eigen::Vector2d last_v = Eigen::Vector2d::Zero();
  double t_arrive = -1;
  for (int k = 0; k < 5000; ++k) {
    g.advance(dt);
    EXPECT_LE(std::abs(g.rate()[0]), 0.5 + 1e-12);
    EXPECT_LE(std::abs(g.rate()[1]), 2.0 + 1e-12);
    // One period of acceleration bound, and at most two on the step that lands on the target.
    const bool landing = g.position()[0] == 1.0 && last_v[0] != 0.0;
    EXPECT_LE(std::abs(g.rate()[0] - last_v[0]), (landing ? 2.0 : 1.0) * dt + 1e-9) << k;
    last_v = g.rate();
    if (t_arrive < 0 && g.position()[0] == 1.0) t_arrive = k * dt;
  }
  EXPECT_EQ(g.position()[0], 1.0);
  EXPECT_EQ(g.position()[1], -1.0);
  EXPECT_EQ(g.rate()[0], 0.0);
  // Trapezoid: 0.5 s up, 1.5 s at 0.5, 0.5 s down = 2.5 s for 1 rad.
  EXPECT_NEAR(t_arrive, 2.5, 0.02);
}

TEST(ReferenceGenerator, UnboundedStepsToTheTarget) {
  ReferenceGenerator<1> g;
  g.reset(Eigen::Matrix<double, 1, 1>(0));
  g.set_target(0, 3.0);
  g.advance(1e-3);
  EXPECT_EQ(g.position()[0], 3.0);
  EXPECT_EQ(g.rate()[0], 0.0);
}

TEST(CommandLimiter, AccelerationLimitKeepsTheDirectionOfChange) {
  CommandLimiter<3> l;
  l.set_limits(Eigen::Vector3d::Constant(10), Eigen::Vector3d(1, 2, 4));
  Eigen::Vector3d cmd(1, 1, 1);
  const auto info = l.apply(cmd, 0.01);
  EXPECT_TRUE(info.finite);
  EXPECT_NEAR(info.acceleration_scale, 0.01, 1e-12);  // joint 0 allows 0.01 per cycle
  EXPECT_NEAR(cmd[0], 0.01, 1e-12);
  EXPECT_NEAR(cmd[1], 0.01, 1e-12);
  EXPECT_NEAR(cmd[2], 0.01, 1e-12);
}

TEST(CommandLimiter, NonFiniteBecomesZero) {
  CommandLimiter<3> l;
  Eigen::Vector3d cmd(0.1, std::nan(""), 0.1);
  const auto info = l.apply(cmd, 0.001);
  EXPECT_FALSE(info.finite);
  EXPECT_EQ(cmd, Eigen::Vector3d::Zero());
}

TEST(Actuation, CartRowsAreEq15) {
  TaskController<Rosta> c;
  Rosta::VectorQ q = Rosta::VectorQ::Zero();
  q[Rosta::drive_x] = 1.2;
  q[Rosta::drive_y] = -0.4;
  const auto P = Rosta::default_parameters();
  c.update_actuation(P, q);
  const auto M = cart_rate_matrix(1.2, -0.4, Rosta::wheel_radius(P), Rosta::track(P));
  EXPECT_EQ(Rosta::na, 8);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 2; ++k) EXPECT_DOUBLE_EQ(c.S()(Rosta::drive_x + r, 6 + k), M(r, k));
  for (int j = 0; j < 6; ++j) EXPECT_EQ(c.S()(j, j), 1.0);
  EXPECT_DOUBLE_EQ(Rosta::wheel_radius(P), 0.1);
  EXPECT_DOUBLE_EQ(Rosta::track(P), 0.5);
}

// A rank-deficient system (two outputs off, as with the camera out of view at RoSta's start)
// has the same rank, damping and command under rounding-level changes of A: the normal
// matrix's eigenvalues resolve singular values only to about sqrt(na eps) sigma_max, so the
// rank tolerance has a floor above that (with the old 1e-10 the null direction's rounding
// noise, ~3e-9 sigma_max here, decided the rank and with it the damping: commands 1e-3 apart).
TEST(ControllerSolve, TheRankOfADeficientSystemIsNotDecidedByRounding) {
  using C = TaskController<Rosta>;
  constexpr int ny = Rosta::ny, nq = Rosta::nq;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1, 1);
  // A = L R: rank 7 of 9, singular values spread over 1e3 .. 1e-1 like RoSta's.
  Eigen::Matrix<double, ny, 7> L;
  Eigen::Matrix<double, 7, nq> R;
  for (int i = 0; i < ny; ++i)
    for (int k = 0; k < 7; ++k) L(i, k) = uni(rng) * std::pow(10.0, 3 - 0.6 * k);
  for (int k = 0; k < 7; ++k)
    for (int j = 0; j < nq; ++j) R(k, j) = uni(rng);
  Rosta::OutputJacobians F;
  F.dq = L * R;  // F.df = 0: A = F_q
  Rosta::VectorQ q = Rosta::VectorQ::Zero();
  q[Rosta::drive_x] = 1.6;
  Rosta::VectorY rhs, wy = Rosta::VectorY::Ones();
  for (int i = 0; i < ny; ++i) rhs[i] = uni(rng);
  wy[3] = wy[4] = 0;  // b.u, b.v off
  const C::VectorA wa = C::VectorA::Ones();
  const auto solve = [&](const Rosta::OutputJacobians& Fk, C::VectorA& qa) {
    C c;
    c.settings().rank_tolerance = 1e-10;  // below the floor: raised to it
    linearize_on(c, Fk, q);
    return c.solve(rhs, wy, wa, qa);
  };
  C::VectorA qa0;
  const ControllerSolveInfo info0 = solve(F, qa0);
  EXPECT_EQ(info0.rank, 7);
  EXPECT_GT(C::kRankFloor, 1e-8);
  for (int trial = 0; trial < 200; ++trial) {
    Rosta::OutputJacobians Fk = F;
    for (int i = 0; i < ny; ++i)
      for (int j = 0; j < nq; ++j) Fk.dq(i, j) *= 1 + 4e-16 * uni(rng);
    C::VectorA qa;
    const ControllerSolveInfo info = solve(Fk, qa);
    ASSERT_EQ(info.rank, info0.rank) << "trial " << trial;
    ASSERT_EQ(info.damping, info0.damping) << "trial " << trial;
    ASSERT_LE((qa - qa0).norm(), 1e-6 * qa0.norm()) << "trial " << trial;
  }
}

}  // namespace
