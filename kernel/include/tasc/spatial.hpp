// tasc spatial math: rigid transforms and the rpy/translation representation.
//
// THE convention (one implementation, used everywhere, see docs/conventions.md):
//
//   * A pose T_a_b is the pose of frame b expressed in frame a: a point with
//     coordinates p_b in b has coordinates p_a = R_a_b * p_b + p_a_b in a.
//     Composition reads left to right along the frames: T_a_c = T_a_b * T_b_c.
//   * The rpy/translation representation is chi = (x, y, z, phi, theta, psi) with
//         T(chi) = Trans(x, y, z) * Rz(psi) * Ry(theta) * Rx(phi),
//     i.e. the seed's Maple rpy2Rt(a, b, c, x, y, z) = Trans(x,y,z) Rz(a) Ry(b) Rx(c)
//     with a = psi (yaw), b = theta (pitch), c = phi (roll).
//   * Angles are extracted with theta in [-pi/2, pi/2]; the representation is
//     singular at theta = +-pi/2 (cos(theta) = 0).
//
// Everything is templated on the scalar so the same code runs on double, on
// automatic-differentiation types and inside generated task code.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products of twist columns
#include <cmath>

namespace tasc {

template <class S>
using Vector3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Matrix3 = Eigen::Matrix<S, 3, 3>;
template <class S>
using Vector6 = Eigen::Matrix<S, 6, 1>;

/// Index of each entry in the rpy/translation vector chi = (x, y, z, phi, theta, psi).
enum XyzRpy : int { kX = 0, kY = 1, kZ = 2, kRoll = 3, kPitch = 4, kYaw = 5 };

/// A rigid transform (R, p). Named by direction at the use site: T_w_o1 is the pose
/// of o1 in w. The rotating/translating members apply an elementary transform on the
/// right (in the moving frame), which is how chains are built: T = T * Rz(q).
template <class S>
struct Pose {
  Matrix3<S> R = Matrix3<S>::Identity();
  Vector3<S> p = Vector3<S>::Zero();

  static Pose identity() { return Pose{}; }

  Pose operator*(const Pose& b) const {
    Pose c;
    c.R.noalias() = R * b.R;
    c.p.noalias() = R * b.p;
    c.p += p;
    return c;
  }
  Pose inverse() const {
    Pose c;
    c.R = R.transpose();
    c.p.noalias() = -(c.R * p);
    return c;
  }
  Vector3<S> transform_point(const Vector3<S>& x) const { return R * x + p; }

  /// T <- T * Rx(angle), T * Ry(angle), T * Rz(angle): only two columns of R change.
  void rotate_x(const S& angle) { rotate_columns(1, 2, angle); }
  void rotate_y(const S& angle) { rotate_columns(2, 0, angle); }
  void rotate_z(const S& angle) { rotate_columns(0, 1, angle); }
  void rotate_axis(int axis, const S& angle) {
    switch (axis) {
      case 0: rotate_x(angle); break;
      case 1: rotate_y(angle); break;
      default: rotate_z(angle); break;
    }
  }
  /// T <- T * Trans(d along local axis).
  void translate_axis(int axis, const S& d) { p += R.col(axis) * d; }
  void translate(const Vector3<S>& d) { p.noalias() += R * d; }

 private:
  // Right-multiplying by a rotation about local axis k mixes the other two columns
  // (i, j) with (i, j, k) cyclic: [ci cj] <- [ci cj] * [[c, -s], [s, c]].
  void rotate_columns(int i, int j, const S& angle) {
    using std::cos;
    using std::sin;
    const S c = cos(angle), s = sin(angle);
    const Vector3<S> ci = R.col(i), cj = R.col(j);
    R.col(i) = ci * c + cj * s;
    R.col(j) = cj * c - ci * s;
  }
};

template <class S>
Matrix3<S> rot_x(const S& a) {
  Pose<S> T;
  T.rotate_x(a);
  return T.R;
}
template <class S>
Matrix3<S> rot_y(const S& a) {
  Pose<S> T;
  T.rotate_y(a);
  return T.R;
}
template <class S>
Matrix3<S> rot_z(const S& a) {
  Pose<S> T;
  T.rotate_z(a);
  return T.R;
}

/// T(chi) = Trans(x, y, z) * Rz(psi) * Ry(theta) * Rx(phi).
template <class S>
Pose<S> pose_from_xyzrpy(const S& x, const S& y, const S& z, const S& phi, const S& theta, const S& psi) {
  Pose<S> T;
  T.p << x, y, z;
  T.rotate_z(psi);
  T.rotate_y(theta);
  T.rotate_x(phi);
  return T;
}
template <class S, class Derived>
Pose<S> pose_from_xyzrpy(const Eigen::MatrixBase<Derived>& chi) {
  return pose_from_xyzrpy<S>(chi(kX), chi(kY), chi(kZ), chi(kRoll), chi(kPitch), chi(kYaw));
}

/// (phi, theta, psi) of R = Rz(psi) Ry(theta) Rx(phi), theta in [-pi/2, pi/2].
template <class S>
Vector3<S> rpy_from_rotation(const Matrix3<S>& R) {
  using std::atan2;
  using std::sqrt;
  Vector3<S> a;
  a(0) = atan2(R(2, 1), R(2, 2));
  a(1) = atan2(-R(2, 0), sqrt(R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0)));
  a(2) = atan2(R(1, 0), R(0, 0));
  return a;
}

/// chi = (x, y, z, phi, theta, psi) of T.
template <class S>
Vector6<S> xyzrpy_from_pose(const Pose<S>& T) {
  Vector6<S> chi;
  chi.template head<3>() = T.p;
  chi.template tail<3>() = rpy_from_rotation(T.R);
  return chi;
}

/// Maps a spatial angular velocity w (expressed in the base frame of R) to the rates
/// (phi', theta', psi') of R = Rz(psi) Ry(theta) Rx(phi):
///   w = psi' ez + theta' Rz ey + phi' Rz Ry ex   =>
///   phi'   = (wx cos psi + wy sin psi) / cos theta
///   theta' = -wx sin psi + wy cos psi
///   psi'   = wz + phi' sin theta
/// Precompute once per pose (RpyRateMap) and apply per Jacobian column.
template <class S>
struct RpyRateMap {
  S c_psi, s_psi, inv_c_theta, s_theta;
  explicit RpyRateMap(const Vector3<S>& rpy) {
    using std::cos;
    using std::sin;
    c_psi = cos(rpy(2));
    s_psi = sin(rpy(2));
    inv_c_theta = S(1) / cos(rpy(1));
    s_theta = sin(rpy(1));
  }
  Vector3<S> operator()(const Vector3<S>& w) const {
    Vector3<S> r;
    r(0) = (w(0) * c_psi + w(1) * s_psi) * inv_c_theta;
    r(1) = w(1) * c_psi - w(0) * s_psi;
    r(2) = w(2) + r(0) * s_theta;
    return r;
  }
};

}  // namespace tasc
