// The configuration of a cell (docs/cell-config.md): everything a deployed `tasc run` needs in
// one YAML file -- the task, the rates, the hardware (a hal file by path, relative to the cell
// file, or inline), the real-time settings, gains, taught targets, the simulated world, the
// DDS face, logging, start and stop. Read once at start-up with hal's YAML reader
// (tasc/hal/yaml_reader.hpp): every error is "file:line:column: error: field 'x.y': ...",
// unknown and repeated keys are refused, every number goes through the range of its
// `tasc run` option (loop::limits). The file's values map onto RunSettings; what is not the
// loop's (the output folder, the DDS face, pacing) is kept as "given or not" for the face.
// `check_cell()` makes the checks a run makes before it moves anything, without opening a bus.
#pragma once

#include <tasc/hal/hal_config.hpp>
#include <tasc/loop/log.hpp>
#include <tasc/loop/settings.hpp>

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tasc::loop {

/// The DDS face of the cell (bindings/dds BridgeSettings and NetworkSettings), each field
/// given in the file or not.
struct CellDds {
  std::optional<bool> enabled, commands;
  std::optional<int> domain;
  std::optional<std::string> interface, ns, config;
  std::optional<double> diagnostics_period, reference_span, gain_max;
};

/// Outputs of the run (the CLI's --log-level, --out, --no-plots, --json, --progress).
struct CellLogging {
  std::optional<LogLevel> level;
  std::optional<std::string> out;
  std::optional<bool> plots, json;
};

struct CellConfig {
  std::string source;                 // the cell file
  RunSettings settings;               // the base settings with the file's values
  std::string hal_file;               // `hal: PATH` resolved against the cell file's directory ("" otherwise)
  bool hal_inline = false;            // `hal:` is a mapping: settings.hal holds it
  std::optional<bool> paced;          // realtime.paced (false: `tasc run --fast`)
  std::optional<bool> confirm_start;  // start.confirm (false: `tasc run --yes`)
  CellDds dds;
  CellLogging logging;
  /// Line and column of every field given ("rate", "gains.a.force_z", "world.blackouts[0]").
  std::map<std::string, std::pair<int, int>> positions;
  /// "file:line:column: error: field 'f': " at the field, else its section, else 1:1.
  std::string error_prefix(const std::string& field) const;
};

/// The largest cell file read (as the hal file's).
inline constexpr std::size_t kMaxCellFileBytes = hal::kMaxConfigFileBytes;

/// Parses a cell file's text onto `base` (e.g. a face's defaults); source names it in errors
/// and is the directory `hal: PATH` is relative to. Throws hal::ConfigError.
CellConfig parse_cell_config(std::string_view text, const std::string& source, const RunSettings& base = {});
/// Reads (bounded: a regular file of at most kMaxCellFileBytes) and parses a cell file.
CellConfig load_cell_config(const std::string& path, const RunSettings& base = {});

/// What check_cell() found.
struct CellCheck {
  std::string task;
  double rate = 0;
  std::string backend;         // "sim" (built-in or a configuration's) or "socketcan"
  std::string hal;             // "built-in", the hal file, or "inline"
  int measurements_bound = 0;  // task measurements bound to a sensor (the built-in sim: every one)
  int drives = 0;
  /// What was not checked (it needs the bus, a DDS network): one sentence each.
  std::vector<std::string> not_checked;
};

/// The checks a run makes before it moves anything, on `settings` (a cell's, after the
/// command line's overrides): validate(), the task, the names in gains, teach, uncertainty,
/// estimate, blackouts and sensor timing against the task (errors at the cell's field when
/// `cell` is given), the simulated world and the kernel's settings, and the hardware as
/// open_hardware() checks it (plan_hardware()) without opening a bus or making a DDS reader.
/// Throws std::invalid_argument or hal::ConfigError naming the file, line and field.
CellCheck check_cell(const RunSettings& settings, const CellConfig* cell = nullptr);

}  // namespace tasc::loop
