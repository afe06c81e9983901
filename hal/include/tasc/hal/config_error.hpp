#pragma once

#include <stdexcept>

namespace tasc::hal {

/// A configuration error; what() is "file:line:column: error: field 'f': ... (value 'v')".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tasc::hal
