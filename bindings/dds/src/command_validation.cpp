#include <tasc/dds/command_validation.hpp>
#include <tasc/names.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace tasc::dds {

namespace {

struct Rejected {
  std::string reason;
};

[[noreturn]] void reject(const char* kind, const std::string& what) {
  throw Rejected{std::string(kind) + ": " + what};
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

int index_of(const std::vector<std::string>& names, const std::string& name) {
  return names::index_of(names, name);
}

}  // namespace

ParameterRange parameter_range(double task_min, double task_max, double default_value) {
  ParameterRange r;
  const double span =
      default_value != 0 ? kParameterFallbackSpan * std::abs(default_value) : kParameterFallbackSpan;
  r.min_from_task = std::isfinite(task_min) && std::abs(task_min) < kUnboundedParameter;
  r.max_from_task = std::isfinite(task_max) && std::abs(task_max) < kUnboundedParameter;
  r.min = r.min_from_task ? task_min : default_value - span;
  r.max = r.max_from_task ? task_max : default_value + span;
  // A fallback side never crosses the task file's other bound.
  if (!r.min_from_task && r.max_from_task) r.min = std::min(r.min, r.max);
  if (!r.max_from_task && r.min_from_task) r.max = std::max(r.max, r.min);
  return r;
}

void apply_parameters(const loop::LoopCommand& c, const loop::LoopLayout& layout,
                      std::vector<double>& values) {
  for (int k = 0; k < c.count; ++k) {
    const loop::LoopChange& ch = c.changes[static_cast<size_t>(k)];
    if (ch.kind != loop::LoopChange::parameter) continue;
    for (size_t p = 0; p < layout.parameter_index.size() && p < values.size(); ++p)
      if (layout.parameter_index[p] == ch.index) values[p] = ch.value;
  }
}

std::string check_model(const loop::LoopCommand& c, const loop::LoopLayout& layout,
                        std::vector<double> values, const loop::LoopState* latest) {
  std::string what;
  for (int k = 0; k < c.count; ++k) {
    const loop::LoopChange& ch = c.changes[static_cast<size_t>(k)];
    if (ch.kind != loop::LoopChange::parameter) continue;
    for (size_t p = 0; p < layout.parameter_index.size(); ++p)
      if (layout.parameter_index[p] == ch.index)
        what += std::string(what.empty() ? "" : ", ") + "'" + layout.parameters[p] + "' = " + num(ch.value);
  }
  if (what.empty() || !layout.model_check) return "";
  apply_parameters(c, layout, values);
  const std::string why = layout.model_check->check(values, latest);
  if (why.empty()) return "";
  return std::string(kWouldFault) + ": parameter " + what + ": " + why;
}

Validation validate(const CommandRequest& c, const loop::LoopLayout& layout, const CommandLimits& limits) {
  Validation v;
  loop::LoopCommand& out = v.command;
  try {
    if (c.mode > static_cast<std::uint8_t>(loop::LoopMode::stop))
      reject(kMalformed,
             "mode " + std::to_string(c.mode) + " is not 0 (unchanged), 1 (run), 2 (hold) or 3 (stop)");
    const size_t total = c.references.size() + c.reference_rates.size() + c.gains.size() + c.weights.size() +
                         c.parameters.size();
    if (total == 0 && c.mode == 0) reject(kMalformed, "the command changes nothing");
    if (total > static_cast<size_t>(loop::kMaxCommandChanges))
      reject(kMalformed,
             std::to_string(total) + " changes, at most " + std::to_string(loop::kMaxCommandChanges));
    out.mode = c.mode;

    const auto each = [&](const NamedValues& values, const char* field, loop::LoopChange::Kind kind) {
      std::set<std::string> seen;
      const bool parameter = kind == loop::LoopChange::parameter;
      for (const auto& [name, value] : values) {
        const std::string where = std::string(field) + " '" + name + "'";
        if (name.empty()) reject(kMalformed, std::string(field) + ": an empty name");
        if (!seen.insert(name).second) reject(kMalformed, where + " is given twice");
        const int i = index_of(parameter ? layout.parameters : layout.outputs, name);
        if (i < 0)
          reject(kUnknownName, where + ": no " + (parameter ? "tunable parameter" : "output") + " of task " +
                                   layout.task + " has that name");
        const bool rate_inf = kind == loop::LoopChange::reference_rate && value == INFINITY;
        if (!std::isfinite(value) && !rate_inf) reject(kNonFinite, where + " = " + num(value));
        const auto k = static_cast<size_t>(i);
        switch (kind) {
          case loop::LoopChange::reference: {
            const double span = limits.reference_span * layout.tolerances[k];
            if (std::abs(value - layout.targets[k]) > span)
              reject(kOutOfLimits, where + " = " + num(value) + " is outside " +
                                       num(layout.targets[k] - span) + " .. " +
                                       num(layout.targets[k] + span) + " " + layout.units[k] +
                                       " (start target +- " + num(limits.reference_span) + " tolerances)");
            break;
          }
          case loop::LoopChange::reference_rate:
            if (!(value > 0)) reject(kOutOfLimits, where + " = " + num(value) + " must be > 0 (inf: step)");
            break;
          case loop::LoopChange::gain:
            if (value < 0 || value > limits.gain_max)
              reject(kOutOfLimits,
                     where + " = " + num(value) + " is outside 0 .. " + num(limits.gain_max) + " 1/s");
            break;
          case loop::LoopChange::weight:
            if (value < 0 || value > limits.weight_max)
              reject(kOutOfLimits, where + " = " + num(value) + " is outside 0 .. " + num(limits.weight_max) +
                                       " (0 switches the constraint off)");
            break;
          case loop::LoopChange::parameter: {
            const double def = k < layout.parameter_default.size() ? layout.parameter_default[k] : 0.0;
            const ParameterRange r = parameter_range(layout.parameter_min[k], layout.parameter_max[k], def);
            if (value < r.min || value > r.max) {
              std::string from;
              if (!r.min_from_task || !r.max_from_task)
                from = " (" + std::string(r.min_from_task ? "" : "min") +
                       (!r.min_from_task && !r.max_from_task ? " and " : "") +
                       (r.max_from_task ? "" : "max") + ": the default " + num(def) + " -/+ " +
                       num(kParameterFallbackSpan) + (def != 0 ? " x |default|" : "") +
                       ", the task file gives none)";
              reject(kOutOfLimits,
                     where + " = " + num(value) + " is outside " + num(r.min) + " .. " + num(r.max) + from);
            }
            break;
          }
        }
        loop::LoopChange& ch = out.changes[static_cast<size_t>(out.count++)];
        ch.kind = kind;
        ch.index = parameter ? layout.parameter_index[k] : i;
        ch.value = value;
      }
    };
    each(c.references, "reference", loop::LoopChange::reference);
    each(c.reference_rates, "reference rate", loop::LoopChange::reference_rate);
    each(c.gains, "gain", loop::LoopChange::gain);
    each(c.weights, "weight", loop::LoopChange::weight);
    each(c.parameters, "parameter", loop::LoopChange::parameter);
    v.accepted = true;
  } catch (const Rejected& r) {
    v = Validation{};
    v.reason = r.reason;
  }
  return v;
}

}  // namespace tasc::dds
