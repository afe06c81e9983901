// The iTaSC way of computing one RoSta control cycle, for comparison with TaskKernel::step:
// Orocos KDL chains for the robot and for the four virtual kinematic chains (VKCs, the
// feature coordinates), dynamic-size Eigen for the products, and the damped
// pseudo-inverse by Eigen::JacobiSVD<Eigen::MatrixXd>. What one step() computes (chi_u
// at its nominal value, 0, as in the kernel without estimator):
//
//  1. robot chain (KDL::Chain, 9 joints): the cart as world -> RotZ(-psi_r) -> TransX(-x_r)
//     -> TransY(-y_r) (T_w_r = inv(Trans(x_r, y_r, 0) Rz(psi_r)), docs/conventions.md
//     section 7) -> cart.top Trans(0.25, 0, 0.9), then the Puma 560 as six segments
//     Joint(RotZ) + KDL::Frame::DH(a, alpha, d, 0) with the standard DH parameters of
//     tasks/templates/puma560.yaml. ChainFkSolverPos_recursive: the flange pose;
//     ChainJntToJacSolver: the 6x9 flange Jacobian in the world frame.
//  2. tool frames (TCP, camera) by KDL::Frame products; the four feature-coordinate
//     vectors in closed form from the relative poses (KDL::Rotation::GetRPY): chi_a =
//     pose of the TCP in f1a, chi_b/c = pose of the hole in the camera, chi_d = the
//     laser's hit point (x, y), rpy and range. (The kernel resolves chi_f by Newton
//     instead; RoSta's loops all have this direct solution.)
//  3. the four VKC Jacobians: one 6-joint KDL chain per feature (TransX, TransY, TransZ,
//     RotZ, RotY, RotX for a, b, c; TransX, TransY, RotZ, RotY, RotX, TransZ(-1) for d),
//     ChainJntToJacSolver, rotated into the world frame (Jacobian::changeBase); the robot
//     Jacobian moved to each loop's reference point (Jacobian::changeRefPoint).
//  4. the loop closure: per loop a 6x6 solve (Eigen::PartialPivLU<MatrixXd>) of
//     J_vkc dchi_f = +-J_robot dchi_q, giving dchi_f/dchi_q (24x9).
//  5. the output Jacobian of the task's output equations (written by hand, as an iTaSC
//     user writes them: k_z a.z, k_phi a.roll, k_theta a.pitch, f x/z and f y/z of both
//     holes, d.z, the cart pose): C_q (11x9) and C_f (11x24), A = C_q + C_f dchi_f/dchi_q
//     (11x9, MatrixXd).
//  6. references (constant, the taught targets) and ydot° = K_p (y_d - z); S(chi_q) of
//     eq. (15) (9x8); the weighted system diag(sqrt(W_y)) A S diag(1/sqrt(W_q)) (11x8);
//     JacobiSVD (thin U, V) and qa' = V diag(sigma / (sigma^2 + lambda^2)) U^T b with the
//     kernel's rank cut and damping rule.
//
// Not computed (the kernel does, so the comparison favours this baseline): L_u and B
// (the chi_u blocks, 30 columns), Newton iterations, the input guard and the command
// limits. All storage is allocated in the constructor.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "rosta_scene.hpp"

namespace tasc::bench {

class KdlCycle {
 public:
  KdlCycle(const Rosta::VectorP& P, const Rosta::VectorY& targets, const RostaKernel::Settings& s);
  ~KdlCycle();
  KdlCycle(const KdlCycle&) = delete;
  KdlCycle& operator=(const KdlCycle&) = delete;

  /// One cycle; false if a loop Jacobian is singular or the command is not finite.
  bool step(const RostaKernel::Inputs& in, RostaKernel::VectorA& command);

  /// After step(): A in tasc's chi_q order (11x9), and chi_f in tasc's layout, for the
  /// self check against the kernel.
  Eigen::Matrix<double, Rosta::ny, Rosta::nq> A() const;
  Rosta::VectorF features() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tasc::bench
