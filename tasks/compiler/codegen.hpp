#pragma once

#include <string>
#include <utility>
#include <vector>

#include "task_spec.hpp"

namespace tasc::taskc {

struct GeneratedCode {
  std::string header;  // <name>.hpp
  std::string source;  // every generated .cpp, concatenated (for tests that search it)
  /// Every file to write, by file name: <name>.hpp, <name>_internal.hpp, <name>.cpp (parameters
  /// and metadata), <name>_kinematics.cpp, <name>_loops_0..3.cpp, <name>_equations.cpp.
  std::vector<std::pair<std::string, std::string>> files;
};

/// Emits readable, fixed-size, allocation-free C++ for the task: loop constraints and
/// their exact Jacobians (one twist column per coordinate-dependent elementary), the
/// output and measurement equations with their symbolic partial derivatives, direct
/// feature resolution where the loop's structure allows it, and the task's metadata.
GeneratedCode generate(const TaskSpec& spec);

}  // namespace tasc::taskc
