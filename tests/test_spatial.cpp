// The spatial convention of tasc (kernel/include/tasc/spatial.hpp):
//   T(chi) = Trans(x, y, z) * Rz(psi) * Ry(theta) * Rx(phi),  chi = (x, y, z, phi, theta, psi),
// checked against Eigen's own geometry module and against the seed's Maple rpy2Rt.
#include <gtest/gtest.h>
#include <tasc/spatial.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using tasc::Pose;

constexpr double kPi = M_PI;

/// The seed's Maple rpy2Rt(a, b, c, x, y, z) = Trans(x, y, z) Rz(a) Ry(b) Rx(c).
Pose<double> rpy2Rt(double a, double b, double c, double x, double y, double z) {
  return tasc::pose_from_xyzrpy(x, y, z, c, b, a);
}

Eigen::Isometry3d eigen_pose(double x, double y, double z, double phi, double theta, double psi) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Vector3d(x, y, z));
  T.rotate(AngleAxisd(psi, Vector3d::UnitZ()));
  T.rotate(AngleAxisd(theta, Vector3d::UnitY()));
  T.rotate(AngleAxisd(phi, Vector3d::UnitX()));
  return T;
}

class Spatial : public ::testing::Test {
 protected:
  std::mt19937_64 rng{20070921};
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  /// rpy angles with theta at least `margin` away from the singularity at +-pi/2.
  Vector3d random_rpy(double margin = 0.05) {
    return {uniform(-kPi, kPi), uniform(-kPi / 2 + margin, kPi / 2 - margin), uniform(-kPi, kPi)};
  }
  Pose<double> random_pose() {
    const Vector3d a = random_rpy();
    return tasc::pose_from_xyzrpy(uniform(-2, 2), uniform(-2, 2), uniform(-2, 2), a(0), a(1), a(2));
  }
};

TEST_F(Spatial, RpyToRotationAndBackRoundTrips) {
  double worst = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vector3d a = random_rpy();
    const Pose<double> T = tasc::pose_from_xyzrpy(0.0, 0.0, 0.0, a(0), a(1), a(2));
    const Vector3d back = tasc::rpy_from_rotation(T.R);
    worst = std::max(worst, (back - a).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-9) << "rpy -> R -> rpy";
}

TEST_F(Spatial, RotationToRpyAndBackRoundTrips) {
  double worst = 0;
  int tested = 0;
  for (int i = 0; i < 5000; ++i) {
    const Matrix3d R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const Vector3d a = tasc::rpy_from_rotation(R);
    if (std::abs(std::abs(a(1)) - kPi / 2) < 0.05) continue;  // near the singularity
    ++tested;
    EXPECT_GE(a(1), -kPi / 2);
    EXPECT_LE(a(1), kPi / 2);
    const Matrix3d back = tasc::pose_from_xyzrpy(0.0, 0.0, 0.0, a(0), a(1), a(2)).R;
    worst = std::max(worst, (back - R).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(tested, 4000);
  EXPECT_LT(worst, 1e-12) << "R -> rpy -> R";
}

TEST_F(Spatial, XyzRpyOfPoseRoundTrips) {
  for (int i = 0; i < 1000; ++i) {
    const Vector3d a = random_rpy();
    tasc::Vector6<double> chi;
    chi << uniform(-3, 3), uniform(-3, 3), uniform(-3, 3), a(0), a(1), a(2);
    const Pose<double> T = tasc::pose_from_xyzrpy<double>(chi);
    const tasc::Vector6<double> back = tasc::xyzrpy_from_pose(T);
    ASSERT_LT((back - chi).cwiseAbs().maxCoeff(), 1e-9) << "chi = " << chi.transpose();
  }
  // The index names of chi.
  EXPECT_EQ(tasc::kX, 0);
  EXPECT_EQ(tasc::kY, 1);
  EXPECT_EQ(tasc::kZ, 2);
  EXPECT_EQ(tasc::kRoll, 3);
  EXPECT_EQ(tasc::kPitch, 4);
  EXPECT_EQ(tasc::kYaw, 5);
}

TEST_F(Spatial, PoseFromXyzRpyIsTransRzRyRx) {
  for (int i = 0; i < 2000; ++i) {
    const double x = uniform(-2, 2), y = uniform(-2, 2), z = uniform(-2, 2);
    const double phi = uniform(-4, 4), theta = uniform(-4, 4), psi = uniform(-4, 4);
    const Pose<double> T = tasc::pose_from_xyzrpy(x, y, z, phi, theta, psi);
    const Eigen::Isometry3d E = eigen_pose(x, y, z, phi, theta, psi);
    ASSERT_LT((T.R - E.linear()).cwiseAbs().maxCoeff(), 1e-14);
    ASSERT_LT((T.p - E.translation()).cwiseAbs().maxCoeff(), 1e-15);
    // The vector overload reads chi in the (x, y, z, phi, theta, psi) order.
    tasc::Vector6<double> chi;
    chi << x, y, z, phi, theta, psi;
    const Pose<double> Tv = tasc::pose_from_xyzrpy<double>(chi);
    ASSERT_EQ(Tv.R, T.R);
    ASSERT_EQ(Tv.p, T.p);
  }
}

TEST_F(Spatial, PureAnglesRotateAboutTheNamedAxes) {
  const double a = 0.7;
  const Matrix3d Rx = AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix();
  const Matrix3d Ry = AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix();
  const Matrix3d Rz = AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(tasc::pose_from_xyzrpy(0.0, 0.0, 0.0, a, 0.0, 0.0).R.isApprox(Rx, 1e-15)) << "phi is roll (x)";
  EXPECT_TRUE(tasc::pose_from_xyzrpy(0.0, 0.0, 0.0, 0.0, a, 0.0).R.isApprox(Ry, 1e-15))
      << "theta is pitch (y)";
  EXPECT_TRUE(tasc::pose_from_xyzrpy(0.0, 0.0, 0.0, 0.0, 0.0, a).R.isApprox(Rz, 1e-15)) << "psi is yaw (z)";
  EXPECT_TRUE(tasc::rot_x(a).isApprox(Rx, 1e-15));
  EXPECT_TRUE(tasc::rot_y(a).isApprox(Ry, 1e-15));
  EXPECT_TRUE(tasc::rot_z(a).isApprox(Rz, 1e-15));
  // Yaw about z maps x onto y (counter-clockwise positive).
  const Vector3d ex = tasc::rot_z(kPi / 2) * Vector3d::UnitX();
  EXPECT_NEAR(ex.y(), 1.0, 1e-15);
  EXPECT_NEAR(ex.x(), 0.0, 1e-15);
}

TEST_F(Spatial, CompositionIsAssociativeAndInverseIsExact) {
  for (int i = 0; i < 1000; ++i) {
    const Pose<double> A = random_pose(), B = random_pose(), C = random_pose();
    const Pose<double> L = (A * B) * C, R = A * (B * C);
    ASSERT_LT((L.R - R.R).cwiseAbs().maxCoeff(), 1e-14);
    ASSERT_LT((L.p - R.p).cwiseAbs().maxCoeff(), 1e-13);

    const Pose<double> I1 = A * A.inverse(), I2 = A.inverse() * A;
    ASSERT_LT((I1.R - Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
    ASSERT_LT(I1.p.cwiseAbs().maxCoeff(), 1e-15);
    ASSERT_LT((I2.R - Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
    ASSERT_LT(I2.p.cwiseAbs().maxCoeff(), 1e-14);

    // T_a_c = T_a_b * T_b_c maps points of c to a through b, as Eigen's isometries do.
    const Vector3d x(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    const Vector3d through = A.transform_point(B.transform_point(x));
    ASSERT_LT(((A * B).transform_point(x) - through).cwiseAbs().maxCoeff(), 1e-14);
    Eigen::Isometry3d EA = Eigen::Isometry3d::Identity(), EB = Eigen::Isometry3d::Identity();
    EA.linear() = A.R;
    EA.translation() = A.p;
    EB.linear() = B.R;
    EB.translation() = B.p;
    ASSERT_LT(((EA * EB) * x - through).cwiseAbs().maxCoeff(), 1e-14);
  }
  const Pose<double> I = Pose<double>::identity();
  EXPECT_EQ(I.R, Matrix3d::Identity());
  EXPECT_EQ(I.p, Vector3d::Zero());
}

TEST_F(Spatial, InPlaceRotationsAndTranslationsActInTheMovingFrame) {
  for (int i = 0; i < 1000; ++i) {
    const Pose<double> T0 = random_pose();
    const double a = uniform(-4, 4), d = uniform(-2, 2);
    Pose<double> Tx = T0, Ty = T0, Tz = T0;
    Tx.rotate_x(a);
    Ty.rotate_y(a);
    Tz.rotate_z(a);
    ASSERT_LT((Tx.R - T0.R * tasc::rot_x(a)).cwiseAbs().maxCoeff(), 1e-14);
    ASSERT_LT((Ty.R - T0.R * tasc::rot_y(a)).cwiseAbs().maxCoeff(), 1e-14);
    ASSERT_LT((Tz.R - T0.R * tasc::rot_z(a)).cwiseAbs().maxCoeff(), 1e-14);
    ASSERT_EQ(Tx.p, T0.p);
    ASSERT_EQ(Ty.p, T0.p);
    ASSERT_EQ(Tz.p, T0.p);
    for (int axis = 0; axis < 3; ++axis) {
      Pose<double> Tr = T0;
      Tr.rotate_axis(axis, a);
      const Matrix3d& expected = axis == 0 ? Tx.R : axis == 1 ? Ty.R : Tz.R;
      ASSERT_EQ(Tr.R, expected) << "rotate_axis(" << axis << ")";

      Pose<double> Tt = T0, step;
      Tt.translate_axis(axis, d);
      step.p[axis] = d;
      const Pose<double> ref = T0 * step;  // T * Trans(d along local axis)
      ASSERT_LT((Tt.p - ref.p).cwiseAbs().maxCoeff(), 1e-14);
      ASSERT_EQ(Tt.R, T0.R);
    }
    const Vector3d v(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    Pose<double> Tv = T0;
    Tv.translate(v);
    ASSERT_LT((Tv.p - T0.transform_point(v)).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST_F(Spatial, RepeatedInPlaceRotationsStayOrthonormal) {
  Pose<double> T;
  for (int i = 0; i < 100000; ++i) T.rotate_axis(i % 3, uniform(-1, 1));
  EXPECT_LT((T.R.transpose() * T.R - Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-11);
  EXPECT_NEAR(T.R.determinant(), 1.0, 1e-11);
}

TEST_F(Spatial, SeedHoleFrameRxPiFlipsZ) {
  // Tf1bT0o1 := rpy2Rt(0, 0, Pi, 0.1, -0.1, 0.1e-2): the hole frame faces the camera.
  const Pose<double> hole = rpy2Rt(0, 0, kPi, 0.1, -0.1, 0.001);
  EXPECT_LT((hole.R - tasc::rot_x(kPi)).cwiseAbs().maxCoeff(), 1e-15) << "rpy2Rt(0, 0, Pi) = Rx(pi)";
  EXPECT_LT((hole.R - Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()).cwiseAbs().maxCoeff(), 1e-15);
  const Vector3d z = hole.R * Vector3d::UnitZ();
  EXPECT_LT((z - Vector3d(0, 0, -1)).norm(), 1e-15) << "z axis points down";
  EXPECT_LT((hole.R * Vector3d::UnitX() - Vector3d::UnitX()).norm(), 1e-15) << "x axis kept";
  EXPECT_EQ(hole.p, Vector3d(0.1, -0.1, 0.001));
  // A point 0.2 in front of the hole (along its z) lies below the workpiece surface.
  EXPECT_NEAR(hole.transform_point(Vector3d(0, 0, 0.2)).z(), 0.001 - 0.2, 1e-15);
  // rpy2Rt's first angle is the yaw: rpy2Rt(Pi/2, 0, 0) turns x onto y.
  EXPECT_LT((rpy2Rt(kPi / 2, 0, 0, 0, 0, 0).R * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 1e-15);
  // ... and its second the pitch: rpy2Rt(0, Pi/2, 0) turns z onto x.
  EXPECT_LT((rpy2Rt(0, kPi / 2, 0, 0, 0, 0).R * Vector3d::UnitZ() - Vector3d::UnitX()).norm(), 1e-15);
}

TEST_F(Spatial, RpyRateMapMatchesNumericalDerivative) {
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d a = random_rpy(0.1);
    const Matrix3d R0 = tasc::pose_from_xyzrpy(0.0, 0.0, 0.0, a(0), a(1), a(2)).R;
    const Vector3d w(uniform(-2, 2), uniform(-2, 2),
                     uniform(-2, 2));  // spatial (base-frame) angular velocity
    // R(t) = exp([w] t) R0, so R' = [w]x R.
    auto rpy_at = [&](double t) {
      const Matrix3d R = AngleAxisd(w.norm() * t, w.normalized()).toRotationMatrix() * R0;
      return tasc::rpy_from_rotation(R);
    };
    const double h = 1e-6;
    const Vector3d numeric = (rpy_at(h) - rpy_at(-h)) / (2 * h);
    const Vector3d exact = tasc::RpyRateMap<double>(a)(w);
    worst =
        std::max(worst, (numeric - exact).cwiseAbs().maxCoeff() / std::max(1.0, exact.cwiseAbs().maxCoeff()));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST_F(Spatial, RpyRateMapOfPureAxisRates) {
  // At rpy = 0 the map is the identity: w = (phi', theta', psi').
  const tasc::RpyRateMap<double> at_zero(Vector3d::Zero());
  const Vector3d w(0.3, -0.2, 0.5);
  EXPECT_LT((at_zero(w) - w).cwiseAbs().maxCoeff(), 1e-15);
  // A spatial rotation about z only ever changes the yaw.
  const tasc::RpyRateMap<double> tilted(Vector3d(0.4, -0.3, 1.1));
  const Vector3d r = tilted(Vector3d(0, 0, 0.7));
  EXPECT_NEAR(r(0), 0.0, 1e-15);
  EXPECT_NEAR(r(1), 0.0, 1e-15);
  EXPECT_NEAR(r(2), 0.7, 1e-15);
}

}  // namespace
