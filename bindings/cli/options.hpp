// The one home of the command line's value checks: every numeric option of every command
// goes through one of these CLI11 validators, which parse the text strictly (the whole text,
// finite, in range), name the range and its unit in --help, and on error give
// "--option: must be ..., got 'text'". A validator rewrites the text it accepted into a
// canonical form, so CLI11's own conversion afterwards reads exactly the checked value.
// The ranges of `tasc run` are loop::limits (simulation.hpp), shared with
// loop::validate() for the library's callers.
#pragma once

#include <tasc/loop/simulation.hpp>

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tasc::cli {

/// The whole text as a number (decimal or exponent notation, "inf", "nan"), or nothing.
std::optional<double> parse_double(const std::string& text);
/// The whole text as a decimal integer, or nothing.
std::optional<long long> parse_integer(const std::string& text);

/// A finite number within `range`.
CLI::Validator number(const loop::SettingRange& range);
/// A decimal integer in [lo, hi] (`unit` for the message and --help).
CLI::Validator integer(long long lo, long long hi, const char* unit = "");
/// A non-empty decimal unsigned 64-bit integer (a seed).
CLI::Validator unsigned_integer();
/// NAME=VALUE with a non-empty NAME and VALUE a number within `range`.
CLI::Validator named_number(const loop::SettingRange& range);
/// NAME=VALUE with VALUE any number, also inf and nan (`tasc set`: the run checks the values).
CLI::Validator named_any_number();
/// NAME:FROM:TO, FROM and TO in `range`, FROM <= TO.
CLI::Validator named_interval(const loop::SettingRange& range);
/// NAMES:RATE:LATENCY, NAMES comma-separated non-empty names, RATE in `rate`, LATENCY in `latency`.
CLI::Validator named_timing(const loop::SettingRange& rate, const loop::SettingRange& latency);

/// Splits NAME=VALUE that passed named_number / named_any_number.
std::pair<std::string, double> split_named(const std::string& text);
/// Splits NAME:FROM:TO that passed named_interval.
loop::Blackout split_interval(const std::string& text);
/// Splits NAMES:RATE:LATENCY that passed named_timing.
sim::SensorTiming split_timing(const std::string& text);

/// The true world's options (shared by `tasc run` and `tasc simcart`): texts parsed after CLI11.
struct WorldOptions {
  std::vector<std::string> teach, uncertainty, blackouts, sensor_timing;
};
/// --disturbance --seed --noise --teach --uncertainty --blackout --sensor-timing on `cmd`, into s / w.
void add_world_options(CLI::App& cmd, loop::RunSettings& s, WorldOptions& w);
/// The texts of w into s (after parsing: they passed add_world_options' validators).
void apply_world_options(const WorldOptions& w, loop::RunSettings& s);

}  // namespace tasc::cli
