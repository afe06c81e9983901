#include <tasc/runtime/simulation.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace tasc::runtime {

double RunResult::at(size_t row, const std::string& name) const {
  for (size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name) return data[row * columns.size() + c];
  throw std::invalid_argument("no column '" + name + "'");
}

std::vector<double> RunResult::column(const std::string& name) const {
  std::vector<double> v;
  for (size_t r = 0; r < rows(); ++r) v.push_back(at(r, name));
  return v;
}

void write_csv(const RunResult& r, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  for (size_t c = 0; c < r.columns.size(); ++c) out << (c ? "," : "") << r.columns[c];
  out << "\n" << std::setprecision(10);
  for (size_t row = 0; row < r.rows(); ++row) {
    for (size_t c = 0; c < r.columns.size(); ++c) out << (c ? "," : "") << r.data[row * r.columns.size() + c];
    out << "\n";
  }
  if (!out) throw std::runtime_error("error writing " + path);
}

namespace {
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
std::string str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}
}  // namespace

std::string summary_json(const RunResult& r) {
  std::ostringstream o;
  o << "{\"task\": " << str(r.task) << ", \"converged\": " << (r.converged ? "true" : "false")
    << ", \"seconds\": " << num(r.seconds) << ", \"cycles\": " << r.cycles << ", \"faults\": " << r.faults
    << ", \"max_loop_residual\": " << num(r.max_loop_residual)
    << ", \"max_true_loop_residual\": " << num(r.max_true_loop_residual) << ", \"outputs\": [";
  for (size_t i = 0; i < r.outputs.size(); ++i) {
    const auto& x = r.outputs[i];
    o << (i ? ", " : "") << "{\"name\": " << str(x.name) << ", \"unit\": " << str(x.unit)
      << ", \"reference\": " << num(x.reference) << ", \"final\": " << num(x.final)
      << ", \"error\": " << num(x.error) << ", \"tolerance\": " << num(x.tolerance)
      << ", \"converged\": " << (x.converged ? "true" : "false")
      << ", \"time_to_converge\": " << (x.time_to_converge >= 0 ? num(x.time_to_converge) : "null") << "}";
  }
  o << "], \"estimated\": [";
  for (size_t i = 0; i < r.estimated.size(); ++i)
    o << (i ? ", " : "") << "{\"name\": " << str(r.estimated[i])
      << ", \"estimate\": " << num(r.estimate_final[i]) << ", \"true\": " << num(r.estimate_true[i]) << "}";
  o << "]}";
  return o.str();
}

std::string summary_text(const RunResult& r) {
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof line, "%-14s %12s %12s %12s %10s %12s\n", "output", "reference", "final",
                "error", "tolerance", "converged");
  o << line;
  for (const auto& x : r.outputs) {
    char t[32];
    if (x.time_to_converge >= 0)
      std::snprintf(t, sizeof t, "at %.2f s", x.time_to_converge);
    else
      std::snprintf(t, sizeof t, "no");
    std::snprintf(line, sizeof line, "%-14s %12.6g %12.6g %12.3e %10.3g %12s\n", x.name.c_str(), x.reference,
                  x.final, x.error, x.tolerance, t);
    o << line;
  }
  for (size_t i = 0; i < r.estimated.size(); ++i) {
    std::snprintf(line, sizeof line, "estimate %-22s %10.6f (true %10.6f)\n", r.estimated[i].c_str(),
                  r.estimate_final[i], r.estimate_true[i]);
    o << line;
  }
  std::snprintf(line, sizeof line,
                "%s: %s after %.2f s (%d cycles), faults 0x%x, worst |l| of chi_f_hat %.2e\n", r.task.c_str(),
                r.converged ? "converged" : "NOT converged", r.seconds, r.cycles, r.faults,
                r.max_loop_residual);
  o << line;
  return o.str();
}

}  // namespace tasc::runtime
