// tasc: the command line of the tasc control kernel.
#include <CLI/CLI.hpp>

#include <iostream>
#include <stdexcept>

#if TASC_CLI_DDS
#include "dds_commands.hpp"
#endif
#include "run_command.hpp"
#include "task_commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tasc - constraint-based robot task specification, real-time control kernel"};
  app.require_subcommand(1);
  tasc::cli::add_task_commands(app);
  tasc::cli::add_run_command(app);
#if TASC_CLI_DDS
  tasc::cli::add_dds_commands(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::invalid_argument& e) {
    std::cerr << "tasc: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tasc: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
