// The one JSON writer of tasc (Debian's nlohmann-json3-dev): `tasc run --json`, `tasc task
// check --json`, `tasc monitor --json`, `tasc set --json`, the benchmarks' result files.
// A document is built as a tasc::json::Json (keys keep their order) and written by line():
// one line, ", " and ": " between items, strings escaped by nlohmann. Numbers that are not
// finite (NaN, +-inf) are written as null, everywhere (nlohmann's convention; JSON has no
// NaN): a reader sees "no value", never a string in place of a number.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace tasc::json {

using Json = nlohmann::ordered_json;

/// `j` on one line: {"a": 1, "b": [1.5, null], "c": "x\"y"}.
inline std::string line(const Json& j) {
  if (j.is_object()) {
    std::string o = "{";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) o += ", ";
      first = false;
      o += Json(it.key()).dump() + ": " + line(it.value());
    }
    return o + "}";
  }
  if (j.is_array()) {
    std::string o = "[";
    for (size_t i = 0; i < j.size(); ++i) o += (i ? ", " : "") + line(j[i]);
    return o + "]";
  }
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

/// A string as a JSON string literal, quotes included.
inline std::string quoted(std::string_view s) {
  return line(Json(std::string(s)));
}

/// A number as JSON (null if not finite).
inline std::string number(double v) {
  return line(Json(v));
}

}  // namespace tasc::json
