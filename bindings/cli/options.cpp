#include "options.hpp"

#include <tasc/task.hpp>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <tuple>

namespace tasc::cli {

namespace {

std::string canonical(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string in_quotes(const std::string& s) {
  return "'" + s + "'";
}

/// "" or the error of one number of `range` given as `text` (for NAME=VALUE: in `whole`).
std::string number_error(const std::string& text, const loop::SettingRange& range, const std::string& whole) {
  const std::optional<double> v = parse_double(text);
  const std::string in = whole == text ? "" : " in " + in_quotes(whole);
  if (!v) return "expected a number, got " + in_quotes(text) + in;
  if (!range.contains(*v))
    return "must be a finite number in " + range.text() + ", got " + in_quotes(text) + in;
  return "";
}

}  // namespace

std::optional<double> parse_double(const std::string& text) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;  // an overflow is +-inf, caught by the range check
}

std::optional<long long> parse_integer(const std::string& text) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  long long v = 0;
  const auto r = std::from_chars(first, last, v, 10);
  if (first == last || r.ec != std::errc() || r.ptr != last) return std::nullopt;
  return v;
}

CLI::Validator number(const loop::SettingRange& range) {
  return CLI::Validator(
      [range](std::string& s) {
        const std::string e = number_error(s, range, s);
        if (e.empty()) s = canonical(*parse_double(s));
        return e;
      },
      "in " + range.text());
}

CLI::Validator integer(long long lo, long long hi, const char* unit) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]" +
                            (*unit ? std::string(" ") + unit : std::string());
  return CLI::Validator(
      [lo, hi, range](std::string& s) {
        const std::optional<long long> v = parse_integer(s);
        if (!v) return "expected an integer, got " + in_quotes(s);
        if (*v < lo || *v > hi) return "must be an integer in " + range + ", got " + in_quotes(s);
        s = std::to_string(*v);
        return std::string();
      },
      "in " + range);
}

CLI::Validator unsigned_integer() {
  return CLI::Validator(
      [](std::string& s) {
        std::uint64_t v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v, 10);
        if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
          return "expected an unsigned integer in [0, 18446744073709551615], got " + in_quotes(s);
        s = std::to_string(v);
        return std::string();
      },
      "in [0, 2^64 - 1]");
}

namespace {
/// NAME=VALUE; VALUE within `range`, or any number at all without one.
CLI::Validator named(std::optional<loop::SettingRange> range) {
  return CLI::Validator(
      [range](std::string& s) {
        const auto eq = s.find('=');
        if (eq == std::string::npos || eq == 0) return "expected NAME=VALUE, got " + in_quotes(s);
        const std::string value = s.substr(eq + 1);
        const std::optional<double> v = parse_double(value);
        if (!v) return "expected a number, got " + in_quotes(value) + " in " + in_quotes(s);
        if (range)
          if (std::string e = number_error(value, *range, s); !e.empty()) return e;
        s = s.substr(0, eq + 1) + canonical(*v);
        return std::string();
      },
      range ? "NAME=VALUE, VALUE in " + range->text() : "NAME=VALUE");
}
}  // namespace

CLI::Validator named_number(const loop::SettingRange& range) {
  return named(range);
}

CLI::Validator named_any_number() {
  return named(std::nullopt);
}

CLI::Validator named_interval(const loop::SettingRange& range) {
  return CLI::Validator(
      [range](std::string& s) {
        const auto a = s.find(':');
        const auto c = a == std::string::npos ? a : s.find(':', a + 1);
        if (a == std::string::npos || a == 0 || c == std::string::npos ||
            s.find(':', c + 1) != std::string::npos)
          return "expected NAME:FROM:TO, got " + in_quotes(s);
        const std::string from = s.substr(a + 1, c - a - 1), to = s.substr(c + 1);
        for (const std::string* t : {&from, &to})
          if (std::string e = number_error(*t, range, s); !e.empty())
            return (t == &from ? "FROM " : "TO ") + e;
        const double f = *parse_double(from), u = *parse_double(to);
        if (u < f) return "TO must not be before FROM, got " + in_quotes(s);
        s = s.substr(0, a + 1) + canonical(f) + ":" + canonical(u);
        return std::string();
      },
      "NAME:FROM:TO, FROM <= TO in " + range.text());
}

namespace {
/// The comma-separated names of `text` (empty ones kept).
std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> names;
  for (size_t from = 0;;) {
    const size_t comma = text.find(',', from);
    names.push_back(text.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) return names;
    from = comma + 1;
  }
}
}  // namespace

CLI::Validator named_timing(const loop::SettingRange& rate, const loop::SettingRange& latency) {
  return CLI::Validator(
      [rate, latency](std::string& s) {
        const auto a = s.find(':');
        const auto c = a == std::string::npos ? a : s.find(':', a + 1);
        if (a == std::string::npos || c == std::string::npos || s.find(':', c + 1) != std::string::npos)
          return "expected NAMES:RATE:LATENCY, got " + in_quotes(s);
        const std::string names = s.substr(0, a);
        for (const std::string& n : split_names(names))
          if (n.empty())
            return std::string(names.empty() ? "NAMES: no measurement name in "
                                             : "NAMES: an empty name in ") +
                   in_quotes(s);
        const std::string r = s.substr(a + 1, c - a - 1), l = s.substr(c + 1);
        if (std::string e = number_error(r, rate, s); !e.empty()) return "RATE " + e;
        if (std::string e = number_error(l, latency, s); !e.empty()) return "LATENCY " + e;
        s = names + ":" + canonical(*parse_double(r)) + ":" + canonical(*parse_double(l));
        return std::string();
      },
      "NAMES:RATE:LATENCY, RATE in " + rate.text() + ", LATENCY in " + latency.text());
}

std::pair<std::string, double> split_named(const std::string& text) {
  const auto eq = text.find('=');
  const std::optional<double> v = eq == std::string::npos ? std::nullopt : parse_double(text.substr(eq + 1));
  if (!v) throw std::invalid_argument("expected NAME=VALUE, got '" + text + "'");
  return {text.substr(0, eq), *v};
}

namespace {
/// HEAD:X:Y with X and Y numbers (a text that passed named_interval or named_timing), else
/// an error naming `shape`.
std::tuple<std::string, double, double> split_two_numbers(const std::string& text, const char* shape) {
  const auto a = text.find(':'), c = text.rfind(':');
  const std::optional<double> x = a == c ? std::nullopt : parse_double(text.substr(a + 1, c - a - 1)),
                              y = a == c ? std::nullopt : parse_double(text.substr(c + 1));
  if (a == std::string::npos || !x || !y)
    throw std::invalid_argument(std::string("expected ") + shape + ", got '" + text + "'");
  return {text.substr(0, a), *x, *y};
}
}  // namespace

loop::Blackout split_interval(const std::string& text) {
  const auto [name, from, to] = split_two_numbers(text, "NAME:FROM:TO");
  return {{name}, from, to};
}

sim::SensorTiming split_timing(const std::string& text) {
  const auto [names, rate, latency] = split_two_numbers(text, "NAMES:RATE:LATENCY");
  return {split_names(names), rate, latency};
}

void add_world_options(CLI::App& cmd, loop::RunSettings& s, WorldOptions& w) {
  namespace lim = loop::limits;
  cmd.add_option("--disturbance", s.disturbance, "true chi_u = nominal + U(-d, d), m or rad")
      ->transform(number(lim::disturbance))
      ->capture_default_str();
  cmd.add_option("--seed", s.seed, "random seed")->transform(unsigned_integer())->capture_default_str();
  cmd.add_option("--noise", s.noise, "measurement noise std, in units of each output's tolerance")
      ->transform(number(lim::noise))
      ->capture_default_str();
  cmd.add_option("--teach", w.teach,
                 "feature coordinate of the taught pose, NAME=VALUE within the coordinate's range (default "
                 "a.z=-0.005)")
      ->transform(named_number({-kDefaultCoordinateSpan, kDefaultCoordinateSpan, false, "m or rad"}));
  cmd.add_option("--uncertainty", w.uncertainty,
                 "true chi_u offset from nominal, NAME=VALUE (replaces the random one)")
      ->transform(named_number(lim::uncertainty));
  cmd.add_option("--blackout", w.blackouts, "measurements that cannot see, NAME:FROM:TO (seconds)")
      ->transform(named_interval(lim::blackout));
  cmd.add_option(
         "--sensor-timing", w.sensor_timing,
         "measurements read by a sensor with a frame rate and a latency, NAMES:RATE:LATENCY (names or "
         "prefixes, comma-separated; Hz, at most --rate; s), e.g. b,c:30:0.04: the camera's b.u b.v c.u "
         "c.v at 30 Hz, 40 ms late")
      ->transform(named_timing(lim::sensor_rate, lim::sensor_latency));
}

void apply_world_options(const WorldOptions& w, loop::RunSettings& s) {
  // Over values of the same name already there (a cell file's); the first of a name given twice wins.
  const auto set = [](std::map<std::string, double>& m, const std::vector<std::string>& items) {
    std::map<std::string, double> given;
    for (const auto& t : items) given.insert(split_named(t));
    for (const auto& [k, v] : given) m[k] = v;
  };
  set(s.teach, w.teach);
  set(s.uncertainty, w.uncertainty);
  for (const auto& b : w.blackouts) s.blackouts.push_back(split_interval(b));
  for (const auto& t : w.sensor_timing) s.sensor_timing.push_back(split_timing(t));
}

}  // namespace tasc::cli
