// What a compiled task is, as the kernel sees it.
//
// The task compiler (tasks/compiler) turns a task file into a struct
// `tasc::tasks::<name>::Task` that derives from TaskDimensions<...> and provides static,
// allocation-free functions of fixed size (the Pinocchio "Model"):
//
//   loop_constraints(P, q, f, u, l)            l = rpy/translation of each loop product
//   loop_jacobians(P, q, f, u, l, J)           l and J.Lq, J.Lf (per-loop blocks), J.Lu
//   feature_jacobians(P, q, f, u, l, Lf)       l and only the L_f blocks (for Newton on chi_f)
//   outputs(P, q, f, y),   output_jacobians(P, q, f, y, F)        F.dq = F_q, F.df = F_f
//   measurements(P, q, f, z), measurement_jacobians(P, q, f, z, H) H.dq = H_q, H.df = H_f
//   features_direct(P, q, u, f)                chi_f from a true chain, without iteration
//
// P is the vector of tunable parameters (constant parameters are folded into the code).
// Jacobian containers are zero-initialised on construction and the generated code only
// writes the entries that can be non-zero, so their sparsity pattern stays exact.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>

namespace tasc {

/// The span a coordinate is given when its task file declares no `range` (its units: m or
/// rad). The kernel treats a robot coordinate outside its range (widened by a margin) as an
/// implausible input.
inline constexpr double kDefaultCoordinateSpan = 1e3;

struct CoordinateInfo {
  const char* name;
  const char* group;
  double nominal;
  double min = -kDefaultCoordinateSpan;  // the declared range (joint limits), else the default span
  double max = kDefaultCoordinateSpan;
};

struct CoordinateGroupInfo {
  const char* name;
  int offset;
  int size;
};

struct ParameterInfo {
  const char* name;
  double value;  // default (tunable) or the folded value (constant)
  bool tunable;
  int index;  // into P when tunable, else -1
  const char* unit;
  double min, max;
};

struct LoopInfo {
  const char* name;
  const char* feature_group;
  int row;             // first of its 6 rows in l
  int feature_offset;  // first of its 6 columns in chi_f
  bool direct;         // features_direct() resolves it without iteration
  const char* chain;   // the expanded chain, one hop per line
};

struct EquationInfo {
  const char* name;
  const char* expression;
  const char* unit;
  double tolerance;  // |y - y_d| counted as converged
};

/// Eq. (15): the cart coordinates (robot-coordinate indices) and the wheel parameters.
struct DifferentialDriveInfo {
  bool present;
  int x, y, psi;
  const char* radius_param;
  const char* track_param;
};

struct TaskInfo {
  const char* name;
  const char* description;
  const char* source_file;
  std::span<const CoordinateInfo> robot, feature, uncertainty;
  std::span<const CoordinateGroupInfo> robot_groups, feature_groups, uncertainty_groups;
  std::span<const ParameterInfo> parameters;
  std::span<const LoopInfo> loops;
  std::span<const EquationInfo> outputs, measurements;
  DifferentialDriveInfo drive;
};

/// Fixed sizes and workspace types of a compiled task (the generated Task derives from it).
template <int NQ, int NF, int NU, int NY, int NZ, int NP, int NLOOPS>
struct TaskDimensions {
  static constexpr int nq = NQ, nf = NF, nu = NU, ny = NY, nz = NZ, np = NP;
  static constexpr int nloops = NLOOPS, nl = 6 * NLOOPS;
  static_assert(NF == 6 * NLOOPS, "every loop owns a 6-entry feature block");

  using VectorQ = Eigen::Matrix<double, NQ, 1>;
  using VectorF = Eigen::Matrix<double, NF, 1>;
  using VectorU = Eigen::Matrix<double, NU, 1>;
  using VectorY = Eigen::Matrix<double, NY, 1>;
  using VectorZ = Eigen::Matrix<double, NZ, 1>;
  using VectorP = Eigen::Matrix<double, NP, 1>;
  using VectorL = Eigen::Matrix<double, 6 * NLOOPS, 1>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  /// L_f by loop. Zero on construction like the other Jacobian containers: the generated
  /// feature_jacobians() writes only the entries that can be non-zero.
  struct FeatureBlocks : std::array<Matrix6, NLOOPS> {
    FeatureBlocks() {
      for (auto& b : *this) b.setZero();
    }
  };

  struct LoopJacobians {
    Eigen::Matrix<double, 6 * NLOOPS, NQ> Lq;
    FeatureBlocks Lf;  // L_f is block diagonal: loop i touches only its own chi_f block
    Eigen::Matrix<double, 6 * NLOOPS, NU> Lu;
    LoopJacobians() {
      Lq.setZero();
      for (auto& b : Lf) b.setZero();
      Lu.setZero();
    }
  };

  template <int N>
  struct EquationJacobians {
    Eigen::Matrix<double, N, NQ> dq;
    Eigen::Matrix<double, N, NF> df;
    EquationJacobians() {
      dq.setZero();
      df.setZero();
    }
  };
  using OutputJacobians = EquationJacobians<NY>;       // F_q, F_f
  using MeasurementJacobians = EquationJacobians<NZ>;  // H_q, H_f
};

}  // namespace tasc
