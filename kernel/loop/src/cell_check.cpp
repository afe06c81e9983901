// check_cell(): a run's checks before it moves anything, for every compiled task.
#include <tasc/loop/bring_up.hpp>
#include <tasc/loop/cell_config.hpp>
#include <tasc/loop/closed_loop.hpp>
#include <tasc/loop/hardware_setup.hpp>
#include <tasc/names.hpp>
#include <tasc/tasks/dispatch.hpp>

#include <stdexcept>

namespace tasc::loop {

namespace {

template <class Task>
CellCheck check_task(const RunSettings& s, const CellConfig* cell) {
  const TaskInfo& info = Task::info();
  // An error of a name the file gave, at its field (a library caller: the settings' field).
  const auto at = [&](const std::string& field, const std::string& what) {
    return std::invalid_argument((cell ? cell->error_prefix(field) : "run: " + field + ": ") + what);
  };
  const auto each = [&](const std::map<std::string, double>& m, const std::string& field, auto lookup) {
    for (const auto& [name, v] : m) try {
        (void)lookup(info, name);
      } catch (const std::invalid_argument& e) {
        throw at(field + "." + name, e.what());
      }
  };
  each(s.gains, "gains", names::output);
  each(s.teach, "teach", names::feature);
  each(s.uncertainty, "world.uncertainty", names::uncertainty);
  for (const auto& [name, a] : s.limits.actuators) try {
      (void)actuator_index<Task>(name);
    } catch (const std::invalid_argument& e) {
      throw at("limits.actuators." + name, e.what());
    }
  for (const auto& e : s.estimate) try {
      (void)names::uncertainty_subset(info, {e}, "estimate");
    } catch (const std::invalid_argument& x) {
      throw at("estimate", x.what());
    }
  const auto measured = [&](const std::vector<std::string>& names, const std::string& field) {
    for (const auto& n : names)
      if (names::measurement_group(info, n).empty())
        throw at(field + ".measurements", "'" + n + "' matches no measurement of task '" + info.name +
                                              "' (measurements: " + names::known(info.measurements) + ")");
  };
  for (std::size_t i = 0; i < s.blackouts.size(); ++i)
    measured(s.blackouts[i].measurements, "world.blackouts[" + std::to_string(i) + "]");
  for (std::size_t i = 0; i < s.sensor_timing.size(); ++i)
    measured(s.sensor_timing[i].measurements, "world.sensor_timing[" + std::to_string(i) + "]");

  // The run's own checks of the world (teaching, the start) and of the kernel's settings.
  // A world that cannot be built is the teaching's (the taught pose, the start) if the file teaches.
  const std::string file = !cell                            ? ""
                           : cell->positions.count("teach") ? cell->error_prefix("teach")
                                                            : cell->source + ": error: ";
  try {
    const sim::SimulatedWorld<Task> world(world_settings(s));
    (void)kernel_settings<Task>(kernel_defaults<Task>(s));
  } catch (const std::exception& e) {  // std::invalid_argument, std::runtime_error (teaching)
    throw std::invalid_argument(file + e.what());
  }

  // The hardware, as open_hardware() checks it, without opening anything.
  const RobotLayout layout = LoopCore<Task>::layout();
  const HardwarePlan p = plan_hardware(s, layout);
  CellCheck r;
  r.task = info.name;
  r.rate = s.rate;
  r.drives = layout.joints + (layout.cart ? 2 : 0);
  if (p.built_in) {
    r.backend = "sim";
    r.hal = "built-in";
    r.measurements_bound = static_cast<int>(layout.measurements.size());
    return r;
  }
  r.backend = p.config.backend == hal::BackendKind::sim ? "sim" : "socketcan";
  r.hal = cell && cell->hal_inline ? "inline" : s.hal_config;
  r.measurements_bound = static_cast<int>(p.config.measurements.size());
  if (p.config.backend == hal::BackendKind::socketcan)
    r.not_checked.push_back("the bus (" + p.config.canopen.interface +
                            ") is not opened: its drives and sensor nodes answer when a run starts");
  for (const std::size_t i : p.external_sensors)
    r.not_checked.push_back("sensor '" + p.config.sensors[i].name + "' (kind dds, topic " +
                            p.config.sensors[i].topic +
                            ") is not read: its DDS input is made when a run starts");
  return r;
}

}  // namespace

CellCheck check_cell(const RunSettings& s, const CellConfig* cell) {
  try {
    validate(s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(cell ? cell->source + ": error: " + e.what() : e.what());
  }
  bool known = false;
  tasks::for_each_task([&]<class Task>() { known = known || s.task == Task::info().name; });
  if (!known) {
    const std::string what = tasks::unknown_task(s.task);
    throw std::invalid_argument(cell ? cell->error_prefix("task") + what : what);
  }
  return tasks::with_task(s.task, [&]<class Task>() { return check_task<Task>(s, cell); });
}

}  // namespace tasc::loop
