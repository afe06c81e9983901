#pragma once

#include <CLI/CLI.hpp>

namespace tasc::cli {

/// `tasc task list | info | check`
void add_task_commands(CLI::App& app);

}  // namespace tasc::cli
