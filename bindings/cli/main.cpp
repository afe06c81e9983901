// tasc: the command line of the tasc control kernel.
#include <CLI/CLI.hpp>

#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#if TASC_CLI_DDS
#include "dds_commands.hpp"
#include "simcart_command.hpp"
#endif
#include "doctor_command.hpp"
#if TASC_CLI_JOURNAL
#include "journal.hpp"
#endif
#include "run_command.hpp"
#include "task_commands.hpp"

#include <tasc/loop/log.hpp>
#include <tasc/loop/version.hpp>

namespace {

std::string names_of_subcommands(const CLI::App& app) {
  std::string s;
  for (const CLI::App* c : app.get_subcommands([](const CLI::App*) { return true; }))
    s += (s.empty() ? "" : ", ") + c->get_name();
  return s;
}

/// "tasc task" for the task command.
std::string command_path(const CLI::App* a) {
  std::string s = a->get_name();
  for (a = a->get_parent(); a; a = a->get_parent()) s = a->get_name() + " " + s;
  return s;
}

/// A word no command took: the message names it, the command it was given to and the
/// commands there are.
int unexpected(const CLI::App& app) {
  const CLI::App* at = &app;  // the first command, from the top, that was left words
  while (at->remaining_size(false) == 0 && !at->get_subcommands().empty()) at = at->get_subcommands().front();
  const std::vector<std::string> words = at->remaining(false);
  const std::string where = command_path(at);
  const std::string w = words.empty() ? "" : words.front();
  const std::string commands = names_of_subcommands(*at);
  if (!w.empty() && w.front() == '-')
    std::cerr << where << ": unknown option '" << w << "'";
  else if (!commands.empty())
    std::cerr << where << ": unknown command '" << w << "' (commands: " << commands << ")";
  else
    std::cerr << where << ": unexpected argument '" << w << "'";
  if (words.size() > 1) {
    std::cerr << "; also not expected:";
    for (std::size_t i = 1; i < words.size(); ++i) std::cerr << " '" << words[i] << "'";
  }
  std::cerr << "\nRun '" << where << " --help' for more information.\n";
  return static_cast<int>(CLI::ExitCodes::ExtrasError);
}

bool g_log_to_journal = false;

/// --log-level on `cmd` (`tasc` itself, before the command, and `tasc run`): the loop's log
/// level, set while the command line is parsed, before the command runs.
void add_log_level_option(CLI::App& cmd) {
  using tasc::loop::LogLevel;
  cmd.add_option_function<std::string>(
         "--log-level",
         [](const std::string& text) {
           LogLevel level = LogLevel::info;
           tasc::loop::parse_log_level(text, level);  // checked below
           tasc::loop::set_log_level(level);
           tasc::loop::log(LogLevel::debug, "%s: log level %s, to %s", tasc::loop::version_text(),
                           text.c_str(), g_log_to_journal ? "the journal" : "stderr");
         },
         "messages up to this level on stderr (under systemd: to the journal, with their priority): error, "
         "warn, info (default), debug")
      ->type_name("LEVEL")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            LogLevel level;
            if (tasc::loop::parse_log_level(text, level)) return "";
            return "must be one of error, warn, info, debug, got '" + text + "'";
          },
          "error|warn|info|debug"));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tasc - constraint-based robot task specification, real-time control kernel"};
  app.name("tasc");
  app.set_version_flag("--version", tasc::loop::version_text(),
                       "print the version and the git commit it was built from");
  tasc::cli::add_task_commands(app);
  tasc::cli::add_run_command(app);
  tasc::cli::add_config_command(app);
  tasc::cli::add_doctor_command(app);
  add_log_level_option(app);
  add_log_level_option(*app.get_subcommand("run"));
#if TASC_CLI_JOURNAL
  g_log_to_journal = tasc::cli::log_to_journal_under_systemd();
#endif
#if TASC_CLI_DDS
  tasc::cli::add_dds_commands(app);
  tasc::cli::add_simcart_command(app);
#endif
  // A missing command is checked below, after parsing: CLI11's own requirement check comes
  // before its check of unknown words, and would hide the word ("A subcommand is required").
  try {
    app.parse(argc, argv);
    for (const CLI::App* at = &app;;) {
      const auto given = at->get_subcommands();
      const std::string commands = names_of_subcommands(*at);
      if (given.empty() && !commands.empty()) {
        std::cerr << command_path(at) << ": a command is required (commands: " << commands << ")\nRun '"
                  << command_path(at) << " --help' for more information.\n";
        return static_cast<int>(CLI::ExitCodes::RequiredError);
      }
      if (given.empty()) break;
      at = given.front();
    }
  } catch (const CLI::ExtrasError&) {
    return unexpected(app);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::invalid_argument& e) {
    std::cerr << "tasc: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    tasc::loop::log(tasc::loop::LogLevel::error, "%s", e.what());  // "tasc: error: ..." (or the journal)
    return 1;
  }
  return 0;
}
