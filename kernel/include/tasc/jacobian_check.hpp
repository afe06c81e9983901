// Compares a compiled task's exact Jacobians with central finite differences of its own
// value functions at random configurations near the nominal one (`tasc task check`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "task_model.hpp"

namespace tasc {

struct JacobianBlockError {
  std::string block;  // "Lq", "Lf", "Lu", "Fq", "Ff", "Hq", "Hf"
  double max_rel_error = 0;
};

struct JacobianCheckReport {
  std::string task;
  int points = 0;
  double max_rel_error = 0;
  std::vector<JacobianBlockError> blocks;
};

struct JacobianCheckSettings {
  int points = 100;
  std::uint64_t seed = 1;
  // Uniform perturbations around nominal (rad or m): robot coordinates, features (around
  // the directly resolved, closed loop) and uncertainties (calibration errors are small).
  double spread_q = 0.05, spread_f = 0.02, spread_u = 0.01;
  double step = 1e-5;  // central-difference step (scaled by max(1, |x|))
};

/// Relative error of an entry: |J - J_fd| / max(1, |J_fd|); the report keeps the worst per block.
JacobianCheckReport check_jacobians(const TaskModel& task, const JacobianCheckSettings& settings);

}  // namespace tasc
