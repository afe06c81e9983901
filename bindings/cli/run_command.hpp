#pragma once

#include <CLI/CLI.hpp>

namespace tasc::cli {

/// `tasc run`: the simulated closed loop (the main job).
void add_run_command(CLI::App& app);

}  // namespace tasc::cli
