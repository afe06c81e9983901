// The differential-drive cart of the seed's "Mobile Platform" section.
//
// Coordinates: (x_r, y_r, psi_r) is the pose of the WORLD frame seen from the cart frame r
// (planar translation and z-rotation of T_r_w). Wheel speeds (qdot_l, qdot_r) in rad/s,
// wheel radius R, track (wheel distance) B. With the ordinary unicycle
//     v     = R (qdot_l + qdot_r) / 2        forward speed along r's x axis
//     omega = R (qdot_r - qdot_l) / B        yaw rate of the cart, counter-clockwise positive
// a world-fixed point p seen from the cart moves as p' = -v e_x - omega x p, and the world's
// heading seen from the cart turns at -omega. That is exactly eq. (15):
//
//   d/dt [x_r]   [ -R/2 - y_r R/B    -R/2 + y_r R/B ] [qdot_l]
//        [y_r] = [  x_r R/B          -x_r R/B       ] [qdot_r]
//        [psi_r] [  R/B              -R/B           ]
//
// linear in the wheel speeds with no sin/cos, because the cart coordinates are expressed
// in the moving frame. (tests/test_differential_drive.cpp checks it against a unicycle.)
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace tasc {

/// The 3x2 matrix of eq. (15) at (x_r, y_r).
template <class S>
Eigen::Matrix<S, 3, 2> cart_rate_matrix(const S& x_r, const S& y_r, const S& R, const S& B) {
  Eigen::Matrix<S, 3, 2> M;
  const S rb = R / B;
  M << -R / S(2) - y_r * rb, -R / S(2) + y_r * rb,  //
      x_r * rb, -x_r * rb,                          //
      rb, -rb;
  return M;
}

/// Cart pose in the world (x, y, heading) -> (x_r, y_r, psi_r), the pose of the world in r.
template <class S>
Eigen::Matrix<S, 3, 1> cart_coordinates_from_world_pose(const S& x, const S& y, const S& heading) {
  using std::cos;
  using std::sin;
  const S c = cos(heading), s = sin(heading);
  Eigen::Matrix<S, 3, 1> r;
  r << -(c * x + s * y), s * x - c * y, -heading;
  return r;
}

/// Inverse of cart_coordinates_from_world_pose.
template <class S>
Eigen::Matrix<S, 3, 1> world_pose_from_cart_coordinates(const S& x_r, const S& y_r, const S& psi_r) {
  using std::cos;
  using std::sin;
  const S heading = -psi_r, c = cos(heading), s = sin(heading);
  Eigen::Matrix<S, 3, 1> w;
  // p_w_r = -R_w_r * p_r_w
  w << -(c * x_r - s * y_r), -(s * x_r + c * y_r), heading;
  return w;
}

}  // namespace tasc
