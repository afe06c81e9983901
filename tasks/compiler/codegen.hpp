#pragma once

#include <string>

#include "task_spec.hpp"

namespace tasc::taskc {

struct GeneratedCode {
  std::string header;  // <name>.hpp
  std::string source;  // <name>.cpp
};

/// Emits readable, fixed-size, allocation-free C++ for the task: loop constraints and
/// their exact Jacobians (one twist column per coordinate-dependent elementary), the
/// output and measurement equations with their symbolic partial derivatives, direct
/// feature resolution where the loop's structure allows it, and the task's metadata.
GeneratedCode generate(const TaskSpec& spec);

}  // namespace tasc::taskc
