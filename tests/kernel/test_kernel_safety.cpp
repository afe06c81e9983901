// Bad input never reaches a drive: NaN, Inf and absurd values give zero commands and a
// latched fault, without a crash; singular configurations give bounded velocities.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "kernel_fixture.hpp"

namespace {

using namespace tasc;
using namespace tasc::test;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double dt = 1e-3;

TEST(KernelSafety, HealthyCycleCommandsMotion) {
  RostaScene scene;
  auto kernel = scene.make_kernel();
  RostaKernel::VectorA cmd;
  const auto r = kernel.step(scene.in, dt, cmd);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_GT(cmd.norm(), 1e-4) << "the start is away from the goal: something must move";
  EXPECT_TRUE(std::isfinite(cmd.sum()));
}

struct BadInput {
  const char* what;
  void (*spoil)(RostaKernel::Inputs&);
  std::uint32_t fault;
};

class KernelBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(KernelBadInput, ZeroCommandsAndALatchedFault) {
  RostaScene scene;
  auto kernel = scene.make_kernel(true);
  RostaKernel::VectorA cmd;
  for (int k = 0; k < 5; ++k) ASSERT_EQ(kernel.step(scene.in, dt, cmd).faults, 0u);
  ASSERT_GT(cmd.norm(), 0);
  RostaKernel::Inputs bad = scene.in;
  GetParam().spoil(bad);
  const auto r = kernel.step(bad, dt, cmd);
  EXPECT_TRUE(r.faults & GetParam().fault) << GetParam().what << ": faults 0x" << std::hex << r.faults;
  EXPECT_EQ(cmd, RostaKernel::VectorA::Zero()) << GetParam().what;
  // Latched: good input again still commands zero until an explicit reset.
  const auto again = kernel.step(scene.in, dt, cmd);
  EXPECT_EQ(again.faults, 0u);
  EXPECT_NE(again.latched, 0u);
  EXPECT_EQ(cmd, RostaKernel::VectorA::Zero());
  // The estimate was not polluted by the bad cycle.
  EXPECT_TRUE(std::isfinite(kernel.uncertainty_estimate().sum()));
  EXPECT_TRUE(std::isfinite(kernel.feature_estimate().sum()));
  kernel.reset_faults();
  const auto after = kernel.step(scene.in, dt, cmd);
  EXPECT_EQ(after.latched, 0u);
  EXPECT_GT(cmd.norm(), 0) << "after reset the kernel works again";
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, KernelBadInput,
    ::testing::Values(
        BadInput{"NaN force", [](RostaKernel::Inputs& in) { in.z[0] = kNaN; }, kFaultNonFiniteInput},
        BadInput{"Inf image coordinate", [](RostaKernel::Inputs& in) { in.z[3] = kInf; },
                 kFaultNonFiniteInput},
        BadInput{"-Inf laser", [](RostaKernel::Inputs& in) { in.z[7] = -kInf; }, kFaultNonFiniteInput},
        BadInput{"NaN joint position", [](RostaKernel::Inputs& in) { in.q[2] = kNaN; }, kFaultNonFiniteInput},
        BadInput{"Inf cart coordinate", [](RostaKernel::Inputs& in) { in.q[7] = kInf; },
                 kFaultNonFiniteInput},
        BadInput{"absurd force 1e9 N", [](RostaKernel::Inputs& in) { in.z[0] = 1e9; },
                 kFaultImplausibleMeasurement},
        BadInput{"absurd image coordinate 1e7", [](RostaKernel::Inputs& in) { in.z[4] = 1e7; },
                 kFaultImplausibleMeasurement},
        BadInput{"joint position 1e7 rad", [](RostaKernel::Inputs& in) { in.q[2] = 1e7; },
                 kFaultImplausibleRobotState},
        BadInput{"joint position 1e300 rad", [](RostaKernel::Inputs& in) { in.q[4] = 1e300; },
                 kFaultImplausibleRobotState},
        BadInput{"joint positions 1e300 and -1e300 whose sum is finite",
                 [](RostaKernel::Inputs& in) {
                   in.q[0] = 1e300;
                   in.q[1] = -1e300;
                 },
                 kFaultImplausibleRobotState},
        BadInput{"cart 1e5 m away", [](RostaKernel::Inputs& in) { in.q[6] = 1e5; },
                 kFaultImplausibleRobotState},
        BadInput{"joint beyond its limit and margin",
                 [](RostaKernel::Inputs& in) {
                   in.q[1] = Rosta::info().robot[1].max +
                             0.5 * (Rosta::info().robot[1].max - Rosta::info().robot[1].min);
                 },
                 kFaultImplausibleRobotState}),
    [](const ::testing::TestParamInfo<BadInput>& i) {
      std::string n = i.param.what;
      for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return n;
    });

TEST(KernelSafety, InvalidMeasurementsAreIgnoredEvenIfGarbage) {
  // A sensor that cannot see may report anything: its value is not used.
  RostaScene scene;
  auto kernel = scene.make_kernel();
  RostaKernel::VectorA cmd;
  scene.in.valid[3] = false;
  scene.in.z[3] = kNaN;
  const auto r = kernel.step(scene.in, dt, cmd);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_FALSE(kernel.output_active()[3]);
  EXPECT_EQ(r.active_outputs, 10);
  EXPECT_TRUE(std::isfinite(cmd.sum()));
}

TEST(KernelSafety, NonFiniteTimeStepIsAFault) {
  RostaScene scene;
  auto kernel = scene.make_kernel();
  RostaKernel::VectorA cmd = RostaKernel::VectorA::Constant(7);
  EXPECT_TRUE(kernel.step(scene.in, kNaN, cmd).faults & kFaultPeriod);
  EXPECT_EQ(cmd, RostaKernel::VectorA::Zero());
}

/// Everything a cycle may change, to compare before and after a faulted one.
struct KernelState {
  Rosta::VectorF f;
  Rosta::VectorU u;
  Eigen::MatrixXd P;
  explicit KernelState(const RostaKernel& k)
      : f(k.feature_estimate()), u(k.uncertainty_estimate()), P(k.estimator().covariance()) {}
  bool operator==(const KernelState& o) const { return f == o.f && u == o.u && P == o.P; }
};

class KernelBadPeriod : public ::testing::TestWithParam<double> {};

TEST_P(KernelBadPeriod, IsAFaultThatTouchesNoStateAndResetGivesAWorkingKernel) {
  // With the workpiece estimator on: a huge dt used to inflate its covariance (dt = 1e300
  // drove the estimate to ~1e14 and the kernel faulted on every step, even after a reset).
  RostaScene scene;
  auto kernel = scene.make_kernel(true);
  RostaKernel::VectorA cmd;
  for (int k = 0; k < 20; ++k) ASSERT_EQ(kernel.step(scene.in, dt, cmd).faults, 0u);
  const KernelState before(kernel);
  const double bad = GetParam();
  const auto r = kernel.step(scene.in, bad, cmd);
  EXPECT_TRUE(r.faults & kFaultPeriod) << "dt " << bad << ": faults 0x" << std::hex << r.faults;
  EXPECT_EQ(cmd, RostaKernel::VectorA::Zero());
  EXPECT_TRUE(KernelState(kernel) == before) << "dt " << bad << " changed the kernel's state";
  kernel.reset_faults();
  for (int k = 0; k < 20; ++k) {
    const auto good = kernel.step(scene.in, dt, cmd);
    ASSERT_EQ(good.latched, 0u) << "cycle " << k << " after the reset";
  }
  EXPECT_GT(cmd.norm(), 0);
}

INSTANTIATE_TEST_SUITE_P(Periods, KernelBadPeriod,
                         ::testing::Values(1e300, 1e9, 11 * dt, 0.0, -dt, kNaN, kInf, -kInf),
                         [](const ::testing::TestParamInfo<double>& i) {
                           return "case" + std::to_string(i.index);
                         });

TEST(KernelSafety, PeriodRangeFollowsTheSettings) {
  RostaScene scene;
  RostaKernel::Settings s = scene.settings();
  s.nominal_period = 0.02;  // a 50 Hz loop: 20 ms steps are normal, 0.3 s is not
  RostaKernel kernel(s);
  Rosta::VectorF f = Rosta::VectorF::Zero();
  Rosta::features_direct(scene.P, scene.q, scene.u, f);
  ASSERT_TRUE(kernel.start(scene.q, f, scene.targets));
  RostaKernel::VectorA cmd;
  EXPECT_EQ(kernel.step(scene.in, 0.02, cmd).faults, 0u);
  EXPECT_EQ(kernel.step(scene.in, 0.19, cmd).faults, 0u);
  EXPECT_TRUE(kernel.step(scene.in, 0.3, cmd).faults & kFaultPeriod);
}

TEST(KernelSafety, ResetAfterAPollutedEstimateGivesAWorkingKernel) {
  RostaScene scene;
  auto kernel = scene.make_kernel(true);
  RostaKernel::VectorA cmd;
  for (int k = 0; k < 20; ++k) ASSERT_EQ(kernel.step(scene.in, dt, cmd).faults, 0u);
  // An estimate far away (what dt = 1e300 used to leave behind): the loops cannot resolve.
  Rosta::VectorU polluted = kernel.uncertainty_estimate();
  for (int k = 0; k < 6; ++k) polluted[k] = 1e14;
  kernel.set_uncertainty_estimate(polluted);
  EXPECT_NE(kernel.step(scene.in, dt, cmd).faults, 0u);
  EXPECT_EQ(cmd, RostaKernel::VectorA::Zero());
  kernel.reset_faults();
  for (int k = 0; k < 20; ++k) ASSERT_EQ(kernel.step(scene.in, dt, cmd).latched, 0u) << "cycle " << k;
  EXPECT_GT(cmd.norm(), 0);
  for (int k = 0; k < 6; ++k) EXPECT_LT(std::abs(kernel.uncertainty_estimate()[k] - scene.u[k]), 0.1) << k;
  // A non-finite estimate likewise, and start() works again after it.
  polluted[2] = kNaN;
  kernel.set_uncertainty_estimate(polluted);
  Rosta::VectorF f = Rosta::VectorF::Zero();
  Rosta::features_direct(scene.P, scene.q, scene.u, f);
  EXPECT_TRUE(kernel.start(scene.q, f, scene.targets));
  EXPECT_EQ(kernel.step(scene.in, dt, cmd).faults, 0u);
}

TEST(KernelSafety, RobotRangesComeFromTheTask) {
  // The plausibility range of chi_q is the task's coordinate range widened by 10 % of it.
  const auto lo = RostaKernel::robot_range(true), hi = RostaKernel::robot_range(false);
  for (int i = 0; i < Rosta::nq; ++i) {
    const auto& c = Rosta::info().robot[static_cast<size_t>(i)];
    EXPECT_LT(c.min, c.max) << c.name;
    EXPECT_DOUBLE_EQ(lo[i], c.min - 0.1 * (c.max - c.min)) << c.name;
    EXPECT_DOUBLE_EQ(hi[i], c.max + 0.1 * (c.max - c.min)) << c.name;
    EXPECT_LE(c.min, c.nominal) << c.name;
    EXPECT_GE(c.max, c.nominal) << c.name;
  }
}

TEST(KernelSafety, ResolutionThatCannotConvergeIsReported) {
  RostaScene scene;
  RostaKernel::Settings s = scene.settings();
  s.resolution.max_iterations = 1;
  s.resolution.tolerance = 1e-300;  // unreachable
  RostaKernel kernel(s);
  Rosta::VectorF f = Rosta::VectorF::Zero();
  kernel.start(scene.q, f, scene.targets);
  RostaKernel::VectorA cmd;
  const auto r = kernel.step(scene.in, dt, cmd);
  EXPECT_TRUE(r.faults & kFaultResolution);
  EXPECT_FALSE(r.resolution.converged);
  EXPECT_GT(r.resolution.residual, 0);
  EXPECT_EQ(cmd, RostaKernel::VectorA::Zero());
}

TEST(KernelSafety, VelocityLimitsScaleUniformly) {
  RostaScene scene(0.2);  // far from the goal: large desired velocities
  RostaKernel::Settings s = scene.settings();
  s.max_velocity.setConstant(0.05);
  s.max_acceleration.setConstant(1e9);
  RostaKernel limited(s);
  s.max_velocity.setConstant(1e9);
  RostaKernel free(s);
  Rosta::VectorF f = Rosta::VectorF::Zero();
  Rosta::features_direct(scene.P, scene.q, scene.u, f);
  limited.start(scene.q, f, scene.targets);
  free.start(scene.q, f, scene.targets);
  RostaKernel::VectorA a, b;
  limited.step(scene.in, dt, a);
  const auto rf = free.step(scene.in, dt, b);
  ASSERT_EQ(rf.faults, 0u);
  ASSERT_GT(b.cwiseAbs().maxCoeff(), 0.05) << "the test needs a command above the limit";
  EXPECT_LE(a.cwiseAbs().maxCoeff(), 0.05 + 1e-12);
  // Same direction.
  EXPECT_NEAR(a.normalized().dot(b.normalized()), 1.0, 1e-9);
}

TEST(KernelSafety, SingularTaskGivesBoundedVelocities) {
  // Controller on a synthetic, nearly singular system: two outputs that are almost the same
  // function of the first two joints, with conflicting demands. Near singular (sigma_min 5e-5
  // of sigma_max, resolvable): the damping keeps the solution bounded while a plain
  // pseudo-inverse would explode. Closer (1e-7: below what the normal matrix resolves,
  // TaskController::kRankFloor): the direction is null space, bounded without damping.
  for (const double eps : {1e-4, 1e-7}) {
    TaskController<Rosta> c;
    Rosta::OutputJacobians F;
    F.dq.setZero();
    F.df.setZero();
    F.dq(0, 0) = 1;
    F.dq(0, 1) = 1;
    F.dq(1, 0) = 1;
    F.dq(1, 1) = 1 + eps;
    linearize_on(c, F, Rosta::VectorQ::Zero());
    Rosta::VectorY rhs = Rosta::VectorY::Zero(), w = Rosta::VectorY::Zero();
    rhs[0] = 0.1;
    rhs[1] = -0.1;
    w[0] = w[1] = 1;
    TaskController<Rosta>::VectorA qa, wq = TaskController<Rosta>::VectorA::Ones();
    const auto info = c.solve(rhs, w, wq, qa);
    if (eps > 1e-6) {
      EXPECT_EQ(info.rank, 2);
      EXPECT_GT(info.damping, 0.0);
    } else {
      EXPECT_EQ(info.rank, 1);
      EXPECT_EQ(info.damping, 0.0);
    }
    EXPECT_LT(qa.norm(), 100.0) << "eps " << eps << ": the undamped solution would be ~" << 0.2 / eps;
    EXPECT_TRUE(std::isfinite(qa.sum()));
    // Minimum norm: the joints that no active output depends on do not move.
    for (int j = 2; j < Rosta::na; ++j) EXPECT_NEAR(qa[j], 0.0, 1e-12) << j;
  }
}

TEST(KernelSafety, WellConditionedSolveIsExactAndMinimumNorm) {
  TaskController<Rosta> c;
  Rosta::LoopJacobians J;
  for (auto& b : J.Lf) b.setIdentity();
  Rosta::OutputJacobians F;
  F.dq.setZero();
  F.df.setZero();
  F.dq(0, 0) = 2;
  F.dq(0, 1) = 1;  // one output, two joints: a null space
  ASSERT_TRUE(c.factor_loops(J));
  c.linearize(F);
  c.update_actuation(Rosta::default_parameters(), Rosta::VectorQ::Zero());
  Rosta::VectorY rhs = Rosta::VectorY::Zero(), w = Rosta::VectorY::Zero();
  rhs[0] = 1;
  w[0] = 1;
  TaskController<Rosta>::VectorA qa, wq = TaskController<Rosta>::VectorA::Ones();
  const auto info = c.solve(rhs, w, wq, qa);
  EXPECT_EQ(info.damping, 0.0);
  EXPECT_EQ(info.rank, 1);
  EXPECT_NEAR(2 * qa[0] + qa[1], 1.0, 1e-12);
  EXPECT_NEAR(qa[0], 0.4, 1e-12);  // minimum norm: (2, 1) / 5
  EXPECT_NEAR(qa[1], 0.2, 1e-12);
  // A heavier actuator weight on joint 0 shifts the motion to joint 1.
  wq[0] = 100;
  c.solve(rhs, w, wq, qa);
  EXPECT_NEAR(2 * qa[0] + qa[1], 1.0, 1e-9);
  EXPECT_LT(std::abs(qa[0]), 0.1);
  // Weight 0 switches the constraint off: nothing moves.
  w[0] = 0;
  c.solve(rhs, w, wq, qa);
  EXPECT_NEAR(qa.norm(), 0.0, 1e-15);
}

}  // namespace
