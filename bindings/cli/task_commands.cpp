#include "task_commands.hpp"

#include "options.hpp"

#include <tasc/jacobian_check.hpp>
#include <tasc/json.hpp>
#include <tasc/names.hpp>
#include <tasc/task_model.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace tasc::cli {

namespace {

void print_group(const char* title, std::span<const CoordinateInfo> coords,
                 std::span<const CoordinateGroupInfo> groups) {
  std::printf("%s coordinates (%zu):\n", title, coords.size());
  for (const auto& g : groups) {
    std::printf("  %-22s [%2d..%2d]  ", g.name, g.offset, g.offset + g.size - 1);
    for (int i = 0; i < g.size; ++i) {
      const auto& c = coords[static_cast<size_t>(g.offset + i)];
      std::printf("%s%s", i ? ", " : "", c.name + std::string(g.name).size() + 1);
      if (c.nominal != 0) std::printf("=%.6g", c.nominal);
    }
    std::printf("\n");
  }
}

void info(const std::string& name) {
  const TaskModel& task = find_task(name);
  const TaskInfo& t = task.info();
  std::printf("task %s: %s\nsource: %s\n\n", t.name, t.description, t.source_file);
  std::printf("sizes: chi_q %d, chi_f %d, chi_u %d, l %d (%zu loops), y %d, z %d, tunable parameters %d\n\n",
              task.nq(), task.nf(), task.nu(), task.nl(), t.loops.size(), task.ny(), task.nz(), task.np());
  print_group("robot", t.robot, t.robot_groups);
  print_group("feature", t.feature, t.feature_groups);
  print_group("uncertainty", t.uncertainty, t.uncertainty_groups);
  std::printf("\nparameters (%zu):\n", t.parameters.size());
  for (const auto& p : t.parameters)
    std::printf("  %-22s %12.6g %-8s %s\n", p.name, p.value, p.unit, p.tunable ? "tunable" : "constant");
  std::printf("\nloops (%zu):\n", t.loops.size());
  for (const auto& l : t.loops) {
    std::printf("  %s: rows %d..%d, feature group '%s' (chi_f %d..%d), direct resolution: %s\n", l.name,
                l.row, l.row + 5, l.feature_group, l.feature_offset, l.feature_offset + 5,
                l.direct ? "yes" : "no");
    std::istringstream chain(l.chain);
    for (std::string hop; std::getline(chain, hop);) std::printf("      %s\n", hop.c_str());
  }
  std::printf("\noutputs y (%zu):\n", t.outputs.size());
  for (size_t i = 0; i < t.outputs.size(); ++i)
    std::printf("  y%-3zu %-16s = %s\n", i + 1, t.outputs[i].name, t.outputs[i].expression);
  std::printf("\nmeasurements z (%zu):\n", t.measurements.size());
  for (size_t i = 0; i < t.measurements.size(); ++i)
    std::printf("  z%-3zu %-16s = %s\n", i + 1, t.measurements[i].name, t.measurements[i].expression);
  if (t.drive.present)
    std::printf("\ndifferential drive (eq. (15)): x_r = %s, y_r = %s, psi_r = %s, R = %s, B = %s\n",
                t.robot[static_cast<size_t>(t.drive.x)].name, t.robot[static_cast<size_t>(t.drive.y)].name,
                t.robot[static_cast<size_t>(t.drive.psi)].name, t.drive.radius_param, t.drive.track_param);
}

constexpr double kCheckTolerance = 1e-6;
constexpr long long kMaxCheckPoints = 1'000'000;
constexpr loop::SettingRange kToleranceRange{0, 1, true, ""};

int check(const std::string& name, int points, std::uint64_t seed, bool json) {
  const TaskModel& task = find_task(name);
  JacobianCheckSettings s;
  s.points = points;
  s.seed = seed;
  JacobianCheckReport r = check_jacobians(task, s);
  bool ok = r.max_rel_error <= kCheckTolerance;
  if (json) {
    json::Json blocks = json::Json::object();
    for (const auto& b : r.blocks) blocks[b.block] = b.max_rel_error;
    const json::Json o{{"task", r.task},
                       {"points", r.points},
                       {"seed", seed},
                       {"tolerance", kCheckTolerance},
                       {"max_rel_error", r.max_rel_error},
                       {"ok", ok},
                       {"blocks", blocks}};
    std::printf("%s\n", json::line(o).c_str());
  } else {
    std::printf("task %s: exact Jacobians against central finite differences at %d random configurations\n",
                r.task.c_str(), r.points);
    std::printf("near the nominal one (seed %llu); relative error |J - J_fd| / max(1, |J_fd|):\n",
                static_cast<unsigned long long>(seed));
    for (const auto& b : r.blocks) std::printf("  %-3s %.3e\n", b.block.c_str(), b.max_rel_error);
    std::printf("worst %.3e: %s (tolerance %.0e)\n", r.max_rel_error, ok ? "ok" : "FAILED", kCheckTolerance);
  }
  return ok ? 0 : 1;
}

/// Indices of chi_u named by group or coordinate names ("all" for every coordinate).
std::vector<int> uncertainty_subset(const TaskInfo& t, const std::vector<std::string>& names) {
  return names::uncertainty_subset(t, names, "--subset");
}

int observability(const std::string& name, const std::vector<std::string>& names, double tolerance,
                  bool only_valid) {
  const TaskModel& task = find_task(name);
  const TaskInfo& t = task.info();
  const std::vector<int> subset = uncertainty_subset(t, names);
  const Eigen::VectorXd P = task.default_parameters(), q = task.nominal_robot(),
                        u = task.nominal_uncertainty();
  Eigen::VectorXd f = task.nominal_feature();
  if (!task.features_direct(P, q, u, f))
    throw std::runtime_error("task '" + name +
                             "': chi_f cannot be computed directly at the nominal configuration");
  ObservabilityReport r = task.observability(P, q, f, u, subset, only_valid);
  // The rank at the requested tolerance (the model's report uses its default threshold).
  const double top = r.singular_values.size() ? r.singular_values[0] : 0.0;
  r.rank = 0;
  for (Eigen::Index i = 0; i < r.singular_values.size(); ++i)
    if (r.singular_values[i] > tolerance * top && r.singular_values[i] > 0) ++r.rank;
  std::printf("task %s: observability of %zu uncertainty coordinates at the nominal configuration\n", t.name,
              subset.size());
  std::printf("from %d %smeasurements (H_u = -H_f L_f^-1 L_u); tolerance %.3g x largest singular value\n\n",
              r.measurements_used, only_valid ? "valid " : "", tolerance);
  std::printf("singular values:");
  for (Eigen::Index i = 0; i < r.singular_values.size(); ++i) std::printf(" %.3g", r.singular_values[i]);
  std::printf("\nrank %d of %zu: ", r.rank, subset.size());
  if (r.rank == static_cast<int>(subset.size())) {
    std::printf("every direction is observable\n");
    return 0;
  }
  std::printf("%zu direction(s) not observable:\n", subset.size() - static_cast<size_t>(r.rank));
  for (Eigen::Index k = r.rank; k < static_cast<Eigen::Index>(subset.size()); ++k) {
    std::printf("  sigma %.2e:", r.singular_values[k]);
    for (size_t j = 0; j < subset.size(); ++j) {
      const double c = r.directions(static_cast<Eigen::Index>(j), k);
      if (std::abs(c) > 0.05) std::printf(" %+.2f %s", c, t.uncertainty[static_cast<size_t>(subset[j])].name);
    }
    std::printf("\n");
  }
  return 0;
}

}  // namespace

void add_task_commands(CLI::App& app) {
  CLI::App* task = app.add_subcommand("task", "inspect and check compiled tasks");

  task->add_subcommand("list", "list the compiled tasks")->callback([] {
    for (const TaskModel* t : compiled_tasks())
      std::printf("%-16s %s\n", t->info().name, t->info().description);
  });

  auto name = std::make_shared<std::string>();
  CLI::App* inf = task->add_subcommand("info", "coordinates, parameters, loops, outputs and sizes of a task");
  inf->add_option("task", *name, "task name (see `tasc task list`)")->required();
  inf->callback([name] { info(*name); });

  auto points = std::make_shared<int>(100);
  auto seed = std::make_shared<std::uint64_t>(1);
  auto json = std::make_shared<bool>(false);
  CLI::App* chk = task->add_subcommand("check", "exact Jacobians against central finite differences");
  chk->add_option("task", *name, "task name")->required();
  chk->add_option("--points", *points, "random configurations near the nominal one")
      ->transform(integer(1, kMaxCheckPoints))
      ->capture_default_str();
  chk->add_option("--seed", *seed, "random seed")->transform(unsigned_integer())->capture_default_str();
  chk->add_flag("--json", *json, "print one JSON object");
  chk->callback([name, points, seed, json] {
    int rc = check(*name, *points, *seed, *json);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });

  auto subset = std::make_shared<std::vector<std::string>>();
  auto tolerance = std::make_shared<double>(1e-6);
  CLI::App* obs = task->add_subcommand(
      "observability",
      "singular values of the measurement Jacobian over a chi_u subset; unobservable directions");
  obs->add_option("task", *name, "task name")->required();
  obs->add_option("--subset", *subset, "uncertainty groups or coordinates (default: the first group; 'all')");
  obs->add_option(
         "--tolerance", *tolerance,
         "relative singular-value threshold: a direction is observable if its singular value exceeds "
         "this times the largest")
      ->transform(number(kToleranceRange))
      ->capture_default_str();
  auto only_valid = std::make_shared<bool>(false);
  obs->add_flag("--valid-only", *only_valid, "only measurements whose model holds at the nominal point");
  obs->callback([name, subset, tolerance, only_valid] {
    std::vector<std::string> names = *subset;
    if (names.empty()) names.push_back(find_task(*name).info().uncertainty_groups[0].name);
    observability(*name, names, *tolerance, *only_valid);
  });
}

}  // namespace tasc::cli
