// One home for finding a task's entries by name: coordinates, outputs, measurements,
// parameters (a single index), subsets of chi_u (groups or coordinates, as `--estimate`
// and the C / Python kernels take them) and groups of measurements (a name or a prefix,
// as blackouts and sensor timings take them). Every face (tasc run, the C API, Python,
// DDS) looks names up here and reports an unknown one with the same wording:
//
//   task 'rosta' has no output named 'b.w'                      (no_such)
//   task 'rosta' has no output named 'b.w' (known: a.force_z, ...)   (find)
//
// Not real-time (strings and vectors).
#pragma once

#include <tasc/task.hpp>

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tasc::names {

namespace detail {
inline std::string_view name_of(std::string_view s) {
  return s;
}
template <class T>
requires requires(const T& t) {
  t.name;
}
std::string_view name_of(const T& t) {
  return std::string_view(t.name);
}
}  // namespace detail

/// The index of `name` in `entries` (anything with a `.name`, or strings); -1 if none.
template <class Range>
int index_of(const Range& entries, std::string_view name) {
  int i = 0;
  for (const auto& e : entries) {
    if (detail::name_of(e) == name) return i;
    ++i;
  }
  return -1;
}

/// "task 'T' has no K named 'N'": the one wording of an unknown name.
inline std::string no_such(std::string_view task, std::string_view kind, std::string_view name) {
  return "task '" + std::string(task) + "' has no " + std::string(kind) + " named '" + std::string(name) +
         "'";
}

/// "a, b, c": the names of `entries`.
template <class Range>
std::string known(const Range& entries) {
  std::string k;
  for (const auto& e : entries) k += (k.empty() ? "" : ", ") + std::string(detail::name_of(e));
  return k;
}

/// The index of `name` in `entries`; throws std::invalid_argument with no_such() and the
/// known names.
template <class Range>
int find(const Range& entries, std::string_view name, std::string_view task, std::string_view kind) {
  const int i = index_of(entries, name);
  if (i < 0) throw std::invalid_argument(no_such(task, kind, name) + " (known: " + known(entries) + ")");
  return i;
}

inline int output(const TaskInfo& t, std::string_view name) {
  return find(t.outputs, name, t.name, "output");
}
inline int measurement(const TaskInfo& t, std::string_view name) {
  return find(t.measurements, name, t.name, "measurement");
}
inline int uncertainty(const TaskInfo& t, std::string_view name) {
  return find(t.uncertainty, name, t.name, "uncertainty coordinate");
}
inline int feature(const TaskInfo& t, std::string_view name) {
  return find(t.feature, name, t.name, "feature coordinate");
}

/// chi_u indices named by `names`, in the order named: a group (all its coordinates) or a
/// coordinate; "default": the first group; "all": every coordinate; "none" or "": nothing.
/// An unknown name throws std::invalid_argument: "<who> names 'x', which is no
/// uncertainty group or coordinate of task 'T' (groups: ...)".
inline std::vector<int> uncertainty_subset(const TaskInfo& t, const std::vector<std::string>& names,
                                           std::string_view who) {
  std::vector<int> subset;
  for (const auto& e : names) {
    if (e == "none" || e.empty()) continue;
    if (e == "all") {
      for (size_t i = 0; i < t.uncertainty.size(); ++i) subset.push_back(static_cast<int>(i));
      continue;
    }
    const std::string name =
        e == "default" ? std::string(t.uncertainty_groups.empty() ? "" : t.uncertainty_groups[0].name) : e;
    if (name.empty()) continue;
    bool found = false;
    for (const auto& g : t.uncertainty_groups)
      if (name == g.name) {
        for (int j = 0; j < g.size; ++j) subset.push_back(g.offset + j);
        found = true;
      }
    if (!found)
      if (const int i = index_of(t.uncertainty, name); i >= 0) subset.push_back(i), found = true;
    if (!found)
      throw std::invalid_argument(std::string(who) + " names '" + name +
                                  "', which is no uncertainty group or coordinate of task '" + t.name +
                                  "' (groups: " + known(t.uncertainty_groups) + ")");
  }
  return subset;
}

/// The measurements a name selects: the one of that name, or every one it prefixes
/// ("b" selects b.u and b.v). Empty if none.
inline std::vector<int> measurement_group(const TaskInfo& t, std::string_view name) {
  std::vector<int> group;
  for (size_t i = 0; i < t.measurements.size(); ++i) {
    const std::string_view m = t.measurements[i].name;
    if (m == name || (m.size() > name.size() && m.substr(0, name.size()) == name && m[name.size()] == '.'))
      group.push_back(static_cast<int>(i));
  }
  return group;
}

}  // namespace tasc::names
