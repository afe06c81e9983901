// The iTaSC-style RoSta cycle with Orocos KDL and dynamic-size Eigen; see kdl_cycle.hpp.
#include "kdl_cycle.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <numbers>

namespace tasc::bench {

namespace {

constexpr double kPi = std::numbers::pi;

// The robot: the cart's three coordinates as joints, the cart top, the Puma 560 (standard
// DH of tasks/templates/puma560.yaml). Joint order: psi_r, x_r, y_r, q1..q6.
KDL::Chain robot_chain() {
  KDL::Chain c;
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ, -1.0)));
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::TransX, -1.0)));
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::TransY, -1.0), KDL::Frame(KDL::Vector(0.25, 0, 0.9))));
  struct Dh {
    double a, alpha, d;
  };
  const Dh links[6] = {{0, kPi / 2, 0},      {0.4318, 0, 0},   {0.0203, -kPi / 2, 0.15005},
                       {0, kPi / 2, 0.4318}, {0, -kPi / 2, 0}, {0, 0, 0}};
  for (const Dh& l : links)
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(l.a, l.alpha, l.d, 0)));
  return c;
}

// A VKC: Trans(x, y, z) Rz(yaw) Ry(pitch) Rx(roll), joints (x, y, z, yaw, pitch, roll).
KDL::Chain rpy_chain() {
  KDL::Chain c;
  for (KDL::Joint::JointType t : {KDL::Joint::TransX, KDL::Joint::TransY, KDL::Joint::TransZ,
                                  KDL::Joint::RotZ, KDL::Joint::RotY, KDL::Joint::RotX})
    c.addSegment(KDL::Segment(KDL::Joint(t)));
  return c;
}

// The laser VKC: Trans(x, y, 0) Rz(yaw) Ry(pitch) Rx(roll) Trans(0, 0, -z), from the
// workpiece to the flange; joints (x, y, yaw, pitch, roll, z), tasc's own order for d.
KDL::Chain laser_chain() {
  KDL::Chain c;
  for (KDL::Joint::JointType t :
       {KDL::Joint::TransX, KDL::Joint::TransY, KDL::Joint::RotZ, KDL::Joint::RotY, KDL::Joint::RotX})
    c.addSegment(KDL::Segment(KDL::Joint(t)));
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::TransZ, -1.0)));
  return c;
}

// chi = (x, y, z, yaw, pitch, roll) of a pose (the VKC joint order of rpy_chain()).
void rpy_coordinates(const KDL::Frame& T, KDL::JntArray& chi) {
  double roll, pitch, yaw;
  T.M.GetRPY(roll, pitch, yaw);
  chi(0) = T.p.x();
  chi(1) = T.p.y();
  chi(2) = T.p.z();
  chi(3) = yaw;
  chi(4) = pitch;
  chi(5) = roll;
}

}  // namespace

struct KdlCycle::Impl {
  Rosta::VectorP P;
  Rosta::VectorY targets, gain, output_weight;
  RostaKernel::VectorA actuator_weight;
  typename TaskController<Rosta>::Settings controller;

  KDL::Chain robot = robot_chain(), vkc_rpy = rpy_chain(), vkc_laser = laser_chain();
  KDL::ChainFkSolverPos_recursive fk{robot};
  KDL::ChainJntToJacSolver robot_jac{robot};
  std::array<KDL::ChainJntToJacSolver, 4> vkc_jac{
      KDL::ChainJntToJacSolver(vkc_rpy), KDL::ChainJntToJacSolver(vkc_rpy), KDL::ChainJntToJacSolver(vkc_rpy),
      KDL::ChainJntToJacSolver(vkc_laser)};
  KDL::JntArray q{9};
  std::array<KDL::JntArray, 4> chi{KDL::JntArray(6), KDL::JntArray(6), KDL::JntArray(6), KDL::JntArray(6)};
  KDL::Frame T_w_fl, T_w_tcp, T_w_cam;
  KDL::Jacobian J_fl{9};
  std::array<KDL::Jacobian, 4> J_vkc{KDL::Jacobian(6), KDL::Jacobian(6), KDL::Jacobian(6), KDL::Jacobian(6)};
  std::array<KDL::Jacobian, 4> J_robot{KDL::Jacobian(9), KDL::Jacobian(9), KDL::Jacobian(9),
                                       KDL::Jacobian(9)};

  // The fixed frames (chi_u = 0).
  const KDL::Frame T_w_wp{KDL::Vector(-1, 0, 1)};
  const KDL::Frame T_w_f1a = T_w_wp * KDL::Frame(KDL::Vector(0.2, 0, 0));
  const KDL::Frame T_w_hole_b = T_w_wp * KDL::Frame(KDL::Rotation::RotX(kPi), KDL::Vector(0.1, -0.1, 0.001));
  const KDL::Frame T_w_hole_c = T_w_wp * KDL::Frame(KDL::Rotation::RotX(kPi), KDL::Vector(0.1, 0.1, 0.001));
  const KDL::Frame T_f1a_w = T_w_f1a.Inverse(), T_wp_w = T_w_wp.Inverse();
  const KDL::Frame T_fl_tcp{KDL::Rotation::RotX(kPi), KDL::Vector(0, 0, 0.3)};
  const KDL::Frame T_fl_cam{KDL::Vector(-0.1, 0, 0.3 - 0.25)};

  // Dynamic-size linear algebra.
  Eigen::PartialPivLU<Eigen::MatrixXd> lu{6};
  Eigen::MatrixXd rhs6 = Eigen::MatrixXd::Zero(6, 9);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(24, 9);  // dchi_f / dchi_q, VKC row order, KDL column order
  Eigen::MatrixXd Cq = Eigen::MatrixXd::Zero(11, 9), Cf = Eigen::MatrixXd::Zero(11, 24);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(11, 9), S = Eigen::MatrixXd::Zero(9, 8),
                  As = Eigen::MatrixXd::Zero(11, 8);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(11), Utb = Eigen::VectorXd::Zero(8), x = Eigen::VectorXd::Zero(8);
  Eigen::VectorXd inv_sqrt_wq = Eigen::VectorXd::Zero(8);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd{11, 8, Eigen::ComputeThinU | Eigen::ComputeThinV};

  bool step(const RostaKernel::Inputs& in, RostaKernel::VectorA& command) {
    // 1. Robot: flange pose and Jacobian.
    q(0) = in.q[Rosta::drive_psi];
    q(1) = in.q[Rosta::drive_x];
    q(2) = in.q[Rosta::drive_y];
    for (int i = 0; i < 6; ++i) q(3 + i) = in.q[i];
    fk.JntToCart(q, T_w_fl);
    robot_jac.JntToJac(q, J_fl);
    // 2. Tool frames and the feature coordinates.
    T_w_tcp = T_w_fl * T_fl_tcp;
    T_w_cam = T_w_fl * T_fl_cam;
    rpy_coordinates(T_f1a_w * T_w_tcp, chi[0]);
    const KDL::Frame T_cam_w = T_w_cam.Inverse();
    rpy_coordinates(T_cam_w * T_w_hole_b, chi[1]);
    rpy_coordinates(T_cam_w * T_w_hole_c, chi[2]);
    {
      const KDL::Frame T = T_wp_w * T_w_fl;  // = Trans(x, y, 0) R Trans(0, 0, -z)
      const double z = -T.p.z() / T.M(2, 2);
      double roll, pitch, yaw;
      T.M.GetRPY(roll, pitch, yaw);
      chi[3](0) = T.p.x() + z * T.M(0, 2);
      chi[3](1) = T.p.y() + z * T.M(1, 2);
      chi[3](2) = yaw;
      chi[3](3) = pitch;
      chi[3](4) = roll;
      chi[3](5) = z;
    }
    // 3. VKC Jacobians in the world frame; the robot Jacobian at each loop's reference point.
    for (int i = 0; i < 4; ++i)
      vkc_jac[static_cast<std::size_t>(i)].JntToJac(chi[static_cast<std::size_t>(i)],
                                                    J_vkc[static_cast<std::size_t>(i)]);
    J_vkc[0].changeBase(T_w_f1a.M);
    J_vkc[1].changeBase(T_w_cam.M);
    J_vkc[2].changeBase(T_w_cam.M);
    J_vkc[3].changeBase(T_w_wp.M);
    J_robot[0] = J_fl;
    J_robot[0].changeRefPoint(T_w_tcp.p - T_w_fl.p);
    J_robot[1] = J_fl;
    J_robot[1].changeRefPoint(T_w_hole_b.p - T_w_fl.p);
    J_robot[2] = J_fl;
    J_robot[2].changeRefPoint(T_w_hole_c.p - T_w_fl.p);
    J_robot[3] = J_fl;
    // 4. Loop closure: J_vkc dchi_f = +J_robot dchi_q (a: TCP, d: flange move with the robot)
    //    or -J_robot dchi_q (b, c: the VKC runs from the moving camera to the fixed hole).
    const double sign[4] = {1, -1, -1, 1};
    for (int i = 0; i < 4; ++i) {
      lu.compute(J_vkc[static_cast<std::size_t>(i)].data);
      if (!(std::abs(lu.determinant()) > 1e-14)) return false;
      rhs6 = sign[i] * J_robot[static_cast<std::size_t>(i)].data;
      X.middleRows(6 * i, 6) = lu.solve(rhs6);
    }
    // 5. Output Jacobian and A = C_q + C_f dchi_f/dchi_q.
    const double kz = P[Rosta::ParameterIndex::a_kz], kphi = P[Rosta::ParameterIndex::a_kphi],
                 ktheta = P[Rosta::ParameterIndex::a_ktheta];
    Cf(0, 2) = kz;
    Cf(1, 5) = kphi;
    Cf(2, 4) = ktheta;
    for (int cam = 0; cam < 2; ++cam) {
      const KDL::JntArray& c = chi[static_cast<std::size_t>(1 + cam)];
      const double focal = P[cam == 0 ? Rosta::ParameterIndex::b_focal : Rosta::ParameterIndex::c_focal];
      const int row = 3 + 2 * cam, col = 6 + 6 * cam;
      Cf(row, col) = focal / c(2);
      Cf(row, col + 2) = -focal * c(0) / (c(2) * c(2));
      Cf(row + 1, col + 1) = focal / c(2);
      Cf(row + 1, col + 2) = -focal * c(1) / (c(2) * c(2));
    }
    Cf(7, 23) = 1;
    Cq(8, 1) = 1;   // x_r
    Cq(9, 2) = 1;   // y_r
    Cq(10, 0) = 1;  // psi_r
    A = Cq;
    A.noalias() += Cf * X;
    // 6. Desired rates, eq. (15), the weighted system and its damped pseudo-inverse.
    int active = 0;
    for (int i = 0; i < Rosta::ny; ++i) {
      const int m = Rosta::output_measurement[static_cast<std::size_t>(i)];
      const bool seen = in.valid[static_cast<std::size_t>(m)];
      const double w = seen && output_weight[i] > 0 ? std::sqrt(output_weight[i]) : 0.0;
      active += w > 0;
      b[i] = seen ? w * gain[i] * (targets[i] - in.z[m]) : 0.0;
    }
    S.setZero();
    for (int i = 0; i < 6; ++i) S(3 + i, i) = 1.0;
    const Eigen::Matrix<double, 3, 2> M =
        cart_rate_matrix(in.q[Rosta::drive_x], in.q[Rosta::drive_y], Rosta::wheel_radius(P), Rosta::track(P));
    S.block(1, 6, 1, 2) = M.row(0);  // x_r
    S.block(2, 6, 1, 2) = M.row(1);  // y_r
    S.block(0, 6, 1, 2) = M.row(2);  // psi_r
    As.noalias() = A * S;
    for (int i = 0; i < Rosta::ny; ++i) {
      const int m = Rosta::output_measurement[static_cast<std::size_t>(i)];
      As.row(i) *=
          in.valid[static_cast<std::size_t>(m)] && output_weight[i] > 0 ? std::sqrt(output_weight[i]) : 0.0;
    }
    for (int j = 0; j < Rosta::na; ++j) inv_sqrt_wq[j] = 1.0 / std::sqrt(actuator_weight[j]);
    As = As * inv_sqrt_wq.asDiagonal();
    svd.compute(As);
    const Eigen::VectorXd& sigma = svd.singularValues();  // descending
    const double cut = controller.rank_tolerance * sigma[0];
    double sigma_min = sigma[0];
    int rank = 0;
    for (int i = 0; i < Rosta::na; ++i)
      if (sigma[i] > cut && sigma[i] > 0) {
        sigma_min = std::min(sigma_min, sigma[i]);
        ++rank;
      }
    double damping2 = 0;
    if (rank > 0 && sigma_min < controller.singular_threshold) {
      const double r = sigma_min / controller.singular_threshold;
      damping2 = controller.max_damping * controller.max_damping * (1.0 - r * r);
    }
    Utb.noalias() = svd.matrixU().transpose() * b;
    for (int i = 0; i < Rosta::na; ++i)
      Utb[i] = (sigma[i] > cut && sigma[i] > 0) ? Utb[i] * sigma[i] / (sigma[i] * sigma[i] + damping2) : 0.0;
    x.noalias() = svd.matrixV() * Utb;
    for (int j = 0; j < Rosta::na; ++j) command[j] = inv_sqrt_wq[j] * x[j];
    return active > 0 && std::isfinite(command.sum());
  }
};

KdlCycle::KdlCycle(const Rosta::VectorP& P, const Rosta::VectorY& targets, const RostaKernel::Settings& s)
    : impl_(std::make_unique<Impl>()) {
  impl_->P = P;
  impl_->targets = targets;
  impl_->gain = s.gain;
  impl_->output_weight = s.output_weight;
  impl_->actuator_weight = s.actuator_weight;
  impl_->controller = s.controller;
}

KdlCycle::~KdlCycle() = default;

bool KdlCycle::step(const RostaKernel::Inputs& in, RostaKernel::VectorA& command) {
  return impl_->step(in, command);
}

Eigen::Matrix<double, Rosta::ny, Rosta::nq> KdlCycle::A() const {
  Eigen::Matrix<double, Rosta::ny, Rosta::nq> out;
  for (int i = 0; i < 6; ++i) out.col(i) = impl_->A.col(3 + i);
  out.col(Rosta::drive_x) = impl_->A.col(1);
  out.col(Rosta::drive_y) = impl_->A.col(2);
  out.col(Rosta::drive_psi) = impl_->A.col(0);
  return out;
}

Rosta::VectorF KdlCycle::features() const {
  Rosta::VectorF f;
  for (int loop = 0; loop < 3; ++loop) {
    const KDL::JntArray& c = impl_->chi[static_cast<std::size_t>(loop)];
    // tasc's a/b/c order: yaw, pitch, roll, x, y, z
    for (int k = 0; k < 3; ++k) {
      f[6 * loop + k] = c(3 + k);
      f[6 * loop + 3 + k] = c(k);
    }
  }
  for (int k = 0; k < 6; ++k) f[18 + k] = impl_->chi[3](k);  // d: x, y, yaw, pitch, roll, z
  return f;
}

}  // namespace tasc::bench
