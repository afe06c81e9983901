// The one YAML reader of tasc's configuration files (the hardware file, docs/hal.md, and the
// cell file, docs/cell-config.md): the bounded read of a file, yaml-cpp's node -> typed value
// with its range, a mapping's unknown and repeated keys, and every error as
// "file:line:column: error: field 'x.y': what (value 'v')" (ConfigError). Generic: it knows no
// schema. A reader may carry a field prefix (a hardware section inline in a cell file reads
// its fields as 'hal.drives[0]...' at the cell file's lines).
#pragma once

#include <tasc/hal/config_error.hpp>

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tasc::hal::yaml {

/// The text of a file: a regular file of at most max_bytes, read without waiting (a
/// directory, device such as /dev/zero, FIFO or socket is refused). Throws ConfigError
/// "path: error: cannot read the <what>: <reason>" (the limit when it is too large).
std::string read_file(const std::string& path, const std::string& what, std::size_t max_bytes);

class Reader {
 public:
  explicit Reader(std::string source, std::string prefix = "")
      : source_(std::move(source)), prefix_(std::move(prefix)) {}

  const std::string& source() const { return source_; }
  const std::string& prefix() const { return prefix_; }
  /// The field as the messages name it: the prefix joined with `field`.
  std::string full(const std::string& field) const { return join(prefix_, field); }

  /// The document of `text`; a syntax error is a ConfigError at its line and column.
  YAML::Node load(std::string_view text) const;
  /// f(), with an exception of yaml-cpp (a structure the checks did not foresee) turned into
  /// a ConfigError at its position, naming the field being read.
  template <class F>
  auto guard(F&& f) -> decltype(f()) {
    try {
      return f();
    } catch (const YAML::Exception& e) {
      throw_yaml(e);
    }
  }

  /// "file:line:column" of a node.
  std::string where(const YAML::Node& n) const;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& field, const std::string& what) const;

  /// The key of a mapping entry as text; a non-scalar key (a list or mapping) is an error at
  /// its line and column.
  std::string key(const YAML::Node& k, const std::string& field) const;
  /// n is a mapping whose keys are all in `known`, none given twice.
  void require_map(const YAML::Node& n, const std::string& field,
                   std::initializer_list<std::string_view> known);
  void require_map(const YAML::Node& n, const std::string& field, const std::vector<std::string_view>& known);

  static std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }
  static int line_of(const YAML::Node& n) { return n.Mark().line + 1; }

  /// A decimal (or 0x hexadecimal) integer in [lo, hi].
  long long integer(const YAML::Node& n, const std::string& field, long long lo, long long hi);
  /// A decimal unsigned 64-bit integer.
  std::uint64_t unsigned_integer(const YAML::Node& n, const std::string& field);
  /// A finite number in (lo, hi] (open_lo) or [lo, hi]; `unit` follows the range in the message.
  double number(const YAML::Node& n, const std::string& field, double lo, double hi, bool open_lo = true,
                const char* unit = "");
  /// true or false.
  bool boolean(const YAML::Node& n, const std::string& field);
  std::string text(const YAML::Node& n, const std::string& field);
  /// A name: letters, digits, '_', '.', '-', '[', ']' (a task coordinate, a sensor, a value).
  std::string name(const YAML::Node& n, const std::string& field);
  /// One of `options` (the message lists them).
  template <class E>
  E choice(const YAML::Node& n, const std::string& field,
           std::initializer_list<std::pair<const char*, E>> options) {
    const std::string v = text(n, field);
    std::string list;
    for (const auto& [k, e] : options) {
      if (v == k) return e;
      list += (list.empty() ? "'" : ", '") + std::string(k) + "'";
    }
    fail(n, field, "expected one of " + list);
  }

 protected:
  std::string field_;  // the field being read, for an exception of yaml-cpp

 private:
  [[noreturn]] void throw_yaml(const YAML::Exception& e) const;
  std::string source_, prefix_;
};

}  // namespace tasc::hal::yaml
