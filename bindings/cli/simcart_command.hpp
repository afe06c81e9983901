#pragma once

#include <CLI/CLI.hpp>

namespace tasc::cli {

/// `tasc simcart`: the simulated cart on a CAN interface with the true world behind its
/// sensors (simcart_command.cpp).
void add_simcart_command(CLI::App& app);

}  // namespace tasc::cli
