#pragma once

#include <CLI/CLI.hpp>

namespace tasc::cli {

/// `tasc run`: the simulated closed loop (the main job).
void add_run_command(CLI::App& app);
/// `tasc config check FILE`: a cell file validated without running.
void add_config_command(CLI::App& app);

}  // namespace tasc::cli
