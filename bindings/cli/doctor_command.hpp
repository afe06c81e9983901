#pragma once

#include <CLI/CLI.hpp>

namespace tasc::cli {

/// `tasc doctor`: the real-time readiness of this PC for a configuration (pass / warn / fail).
void add_doctor_command(CLI::App& app);

}  // namespace tasc::cli
