// The C API (tasc/tasc.h) over the run-time face of the compiled tasks (dynamic_task.hpp).
// Exceptions never cross the C boundary: set-up calls catch them into a status and the
// per-thread message; the cycle calls are noexcept and format messages without allocating.
#include <tasc/tasc.h>
#include <tasc/embed/dynamic_task.hpp>
#include <tasc/names.hpp>
#include <tasc/task_kernel.hpp>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <stdexcept>

static_assert(TASC_FAULT_NON_FINITE_INPUT == tasc::kFaultNonFiniteInput &&
                  TASC_FAULT_IMPLAUSIBLE_MEASUREMENT == tasc::kFaultImplausibleMeasurement &&
                  TASC_FAULT_RESOLUTION == tasc::kFaultResolution &&
                  TASC_FAULT_SINGULAR_LOOP == tasc::kFaultSingularLoop &&
                  TASC_FAULT_NON_FINITE_COMMAND == tasc::kFaultNonFiniteCommand &&
                  TASC_FAULT_PERIOD == tasc::kFaultPeriod &&
                  TASC_FAULT_IMPLAUSIBLE_ROBOT_STATE == tasc::kFaultImplausibleRobotState,
              "the C fault bits are the kernel's");

using tasc::embed::DynamicTask;
using tasc::embed::KernelInstance;
using tasc::embed::SimulatedCell;

struct tasc_kernel {
  std::unique_ptr<KernelInstance> kernel;
  tasc_dimensions dims{};
  bool started = false;
};

struct tasc_sim {
  std::unique_ptr<SimulatedCell> cell;
  tasc_dimensions dims{};
};

namespace {

thread_local char g_message[512] = "";

tasc_status fail(tasc_status s, const char* fmt, ...) noexcept {
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(g_message, sizeof g_message, fmt, ap);
  va_end(ap);
  return s;
}

// For set-up calls: turns an exception into a status and the message.
template <class F>
tasc_status guarded(F&& f) noexcept {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    const bool unknown = std::strstr(e.what(), "unknown task") != nullptr;
    return fail(unknown ? TASC_ERROR_UNKNOWN_NAME : TASC_ERROR_INVALID_ARGUMENT, "%s", e.what());
  } catch (const std::bad_alloc&) {
    return fail(TASC_ERROR_INTERNAL, "out of memory");
  } catch (const std::exception& e) {
    return fail(TASC_ERROR_INTERNAL, "%s", e.what());
  } catch (...) {
    return fail(TASC_ERROR_INTERNAL, "unknown exception");
  }
}

tasc_dimensions dimensions_of(const tasc::TaskModel& m, int na) {
  tasc_dimensions d;
  d.nq = m.nq();
  d.nf = m.nf();
  d.nu = m.nu();
  d.ny = m.ny();
  d.nz = m.nz();
  d.np = m.np();
  d.na = na;
  d.nloops = static_cast<int>(m.info().loops.size());
  return d;
}

const char* task_of(const tasc_kernel* k) noexcept {
  return k->kernel->model().info().name;
}

bool all_finite(const double* v, int n) noexcept {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// First non-finite index, for messages.
int first_non_finite(const double* v, int n) noexcept {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return i;
  return -1;
}

void fault_text(std::uint32_t bits, char* out, size_t size) noexcept {
  out[0] = '\0';
  size_t used = 0;
  for (std::uint32_t b = 1; b != 0 && b <= bits; b <<= 1) {
    if (!(bits & b)) continue;
    const int w = std::snprintf(out + used, size - used, "%s%s", used ? "|" : "", tasc::fault_name(b));
    if (w < 0 || static_cast<size_t>(w) >= size - used) break;
    used += static_cast<size_t>(w);
  }
}

}  // namespace

extern "C" {

const char* tasc_last_error(void) {
  return g_message;
}

const char* tasc_status_string(tasc_status s) {
  switch (s) {
    case TASC_OK: return "ok";
    case TASC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case TASC_ERROR_UNKNOWN_NAME: return "unknown name";
    case TASC_ERROR_NON_FINITE: return "non-finite value";
    case TASC_ERROR_FAULT: return "kernel fault";
    case TASC_ERROR_NOT_STARTED: return "kernel not started";
    case TASC_ERROR_RESOLUTION: return "feature resolution failed";
    case TASC_ERROR_INTERNAL: return "internal error";
  }
  return "unknown status";
}

int tasc_task_count(void) {
  return static_cast<int>(tasc::embed::dynamic_tasks().size());
}

const char* tasc_task_name(int index) {
  const auto all = tasc::embed::dynamic_tasks();
  if (index < 0 || index >= static_cast<int>(all.size())) return nullptr;
  return all[static_cast<size_t>(index)]->model().info().name;
}

void tasc_kernel_settings_init(tasc_kernel_settings* s) {
  if (!s) return;
  const tasc::embed::KernelOptions o;
  s->gain = o.gain;
  s->max_joint_velocity = o.max_joint_velocity;
  s->max_joint_acceleration = o.max_joint_acceleration;
  s->max_wheel_velocity = o.max_wheel_velocity;
  s->max_wheel_acceleration = o.max_wheel_acceleration;
  s->estimate = "default";
  s->estimator_initial_std = o.estimator_initial_std;
  s->measurement_std = o.measurement_std;
  s->period = o.period;
}

tasc_status tasc_kernel_create(const char* task, const tasc_kernel_settings* settings, tasc_kernel** out) {
  if (!out) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_create: out is NULL");
  *out = nullptr;
  if (!task) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_create: task is NULL");
  return guarded([&] {
    tasc_kernel_settings s;
    tasc_kernel_settings_init(&s);
    if (settings) s = *settings;
    tasc::embed::KernelOptions o;
    o.gain = s.gain;
    o.max_joint_velocity = s.max_joint_velocity;
    o.max_joint_acceleration = s.max_joint_acceleration;
    o.max_wheel_velocity = s.max_wheel_velocity;
    o.max_wheel_acceleration = s.max_wheel_acceleration;
    o.estimator_initial_std = s.estimator_initial_std;
    o.measurement_std = s.measurement_std;
    o.period = s.period;
    o.estimate.clear();
    const std::string list = s.estimate ? s.estimate : "none";
    size_t a = 0;
    while (a <= list.size()) {
      size_t b = list.find(',', a);
      if (b == std::string::npos) b = list.size();
      std::string item = list.substr(a, b - a);
      while (!item.empty() && item.front() == ' ') item.erase(item.begin());
      while (!item.empty() && item.back() == ' ') item.pop_back();
      if (!item.empty()) o.estimate.push_back(item);
      a = b + 1;
    }
    const DynamicTask& t = tasc::embed::find_dynamic_task(task);
    auto k = std::make_unique<tasc_kernel>();
    k->kernel = t.make_kernel(o);
    k->dims = dimensions_of(t.model(), t.na());
    *out = k.release();
    return TASC_OK;
  });
}

void tasc_kernel_destroy(tasc_kernel* k) {
  delete k;
}

tasc_status tasc_kernel_dimensions(const tasc_kernel* k, tasc_dimensions* d) {
  if (!k || !d) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_dimensions: NULL argument");
  *d = k->dims;
  return TASC_OK;
}

const char* tasc_kernel_name(const tasc_kernel* k, tasc_name_kind kind, int index) {
  if (!k || index < 0) return nullptr;
  const auto& info = k->kernel->model().info();
  const auto pick = [index](auto span) -> const char* {
    return index < static_cast<int>(span.size()) ? span[static_cast<size_t>(index)].name : nullptr;
  };
  switch (kind) {
    case TASC_ROBOT: return pick(info.robot);
    case TASC_FEATURE: return pick(info.feature);
    case TASC_UNCERTAINTY: return pick(info.uncertainty);
    case TASC_OUTPUT: return pick(info.outputs);
    case TASC_MEASUREMENT: return pick(info.measurements);
    case TASC_PARAMETER:
      for (const auto& p : info.parameters)
        if (p.tunable && p.index == index) return p.name;
      return nullptr;
  }
  return nullptr;
}

tasc_status tasc_kernel_index(const tasc_kernel* k, tasc_name_kind kind, const char* name, int* index) {
  if (!k || !name || !index) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_index: NULL argument");
  for (int i = 0;; ++i) {
    const char* n = tasc_kernel_name(k, kind, i);
    if (!n) break;
    if (std::strcmp(n, name) == 0) {
      *index = i;
      return TASC_OK;
    }
  }
  static const char* const kinds[] = {"robot coordinate", "feature coordinate", "uncertainty coordinate",
                                      "output",           "measurement",        "tunable parameter"};
  const int ki = static_cast<int>(kind);
  const char* what = ki >= 0 && ki < 6 ? kinds[ki] : "entry";
  return guarded([&] {
    return fail(TASC_ERROR_UNKNOWN_NAME, "%s", tasc::names::no_such(task_of(k), what, name).c_str());
  });
}

tasc_status tasc_kernel_output_info(const tasc_kernel* k, int output, tasc_output_info* info) {
  if (!k || !info) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_output_info: NULL argument");
  if (output < 0 || output >= k->dims.ny)
    return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_output_info: output %d is outside 0..%d", output,
                k->dims.ny - 1);
  const auto& o = k->kernel->model().info().outputs[static_cast<size_t>(output)];
  info->name = o.name;
  info->unit = o.unit;
  info->tolerance = o.tolerance;
  info->measurement = k->kernel->output_measurement(output);
  return TASC_OK;
}

tasc_status tasc_kernel_start(tasc_kernel* k, const double* q, const double* y_ref) {
  if (!k || !q || !y_ref) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_start: NULL argument");
  if (const int i = first_non_finite(q, k->dims.nq); i >= 0)
    return fail(TASC_ERROR_NON_FINITE, "tasc_kernel_start: chi_q[%d] (%s) is not finite", i,
                tasc_kernel_name(k, TASC_ROBOT, i));
  if (const int i = first_non_finite(y_ref, k->dims.ny); i >= 0)
    return fail(TASC_ERROR_NON_FINITE, "tasc_kernel_start: reference %d (%s) is not finite", i,
                tasc_kernel_name(k, TASC_OUTPUT, i));
  return guarded([&] {
    if (!k->kernel->start(q, y_ref))
      return fail(TASC_ERROR_RESOLUTION,
                  "tasc_kernel_start: chi_f of task '%s' did not resolve at this chi_q", task_of(k));
    k->started = true;
    return TASC_OK;
  });
}

namespace {
tasc_status step_cycle(const char* call, tasc_kernel* k, const double* q, const double* z,
                       const unsigned char* valid, const double* age, const unsigned char* fresh, double dt,
                       double* command, tasc_cycle_report* report) noexcept {
  if (!k || !q || !z || !valid || !command)
    return fail(TASC_ERROR_INVALID_ARGUMENT, "%s: NULL argument", call);
  const auto zero = [&] {
    for (int j = 0; j < k->dims.na; ++j) command[j] = 0.0;
  };
  if (!k->started) {
    zero();
    return fail(TASC_ERROR_NOT_STARTED, "%s: call tasc_kernel_start first", call);
  }
  for (int i = 0; age && i < k->dims.nz; ++i) {
    if (std::isfinite(age[i]) && age[i] >= 0) continue;
    zero();
    return fail(std::isfinite(age[i]) ? TASC_ERROR_INVALID_ARGUMENT : TASC_ERROR_NON_FINITE,
                "%s: age[%d] (measurement %s) is %g: an age is finite seconds >= 0", call, i,
                tasc_kernel_name(k, TASC_MEASUREMENT, i), age[i]);
  }
  const tasc::embed::CycleOutcome r = k->kernel->step_aged(q, z, valid, age, fresh, dt, command);
  if (report) {
    report->faults = r.faults;
    report->latched = r.latched;
    report->resolution_iterations = r.resolution_iterations;
    report->resolution_residual = r.resolution_residual;
    report->estimator_used = r.estimator_used;
    report->active_outputs = r.active_outputs;
    report->sigma_min = r.sigma_min;
    report->damping = r.damping;
    report->stale = r.stale;
  }
  if (r.latched) {
    char text[256];
    fault_text(r.latched, text, sizeof text);
    return fail(TASC_ERROR_FAULT, "task '%s': kernel fault latched (%s); commands are zero until reset",
                task_of(k), text);
  }
  return TASC_OK;
}
}  // namespace

tasc_status tasc_kernel_step(tasc_kernel* k, const double* q, const double* z, const unsigned char* valid,
                             double dt, double* command, tasc_cycle_report* report) {
  return step_cycle("tasc_kernel_step", k, q, z, valid, nullptr, nullptr, dt, command, report);
}

tasc_status tasc_kernel_step_aged(tasc_kernel* k, const double* q, const double* z,
                                  const unsigned char* valid, const double* age, const unsigned char* fresh,
                                  double dt, double* command, tasc_cycle_report* report) {
  return step_cycle("tasc_kernel_step_aged", k, q, z, valid, age, fresh, dt, command, report);
}

tasc_status tasc_kernel_reset_faults(tasc_kernel* k) {
  if (!k) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_reset_faults: NULL kernel");
  k->kernel->reset_faults();
  return TASC_OK;
}

tasc_status tasc_kernel_set_reference(tasc_kernel* k, const double* y) {
  if (!k || !y) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_set_reference: NULL argument");
  if (const int i = first_non_finite(y, k->dims.ny); i >= 0)
    return fail(TASC_ERROR_NON_FINITE, "tasc_kernel_set_reference: reference %d (%s) is not finite", i,
                tasc_kernel_name(k, TASC_OUTPUT, i));
  k->kernel->set_reference(y);
  return TASC_OK;
}

namespace {
tasc_status check_index(const tasc_kernel* k, int i, int n, const char* what, const char* call) noexcept {
  if (!k) return fail(TASC_ERROR_INVALID_ARGUMENT, "%s: NULL kernel", call);
  if (i < 0 || i >= n)
    return fail(TASC_ERROR_INVALID_ARGUMENT, "%s: %s index %d is outside 0..%d of task '%s'", call, what, i,
                n - 1, task_of(k));
  return TASC_OK;
}
}  // namespace

tasc_status tasc_kernel_set_gain(tasc_kernel* k, int output, double kp) {
  if (auto s = check_index(k, output, k ? k->dims.ny : 0, "output", "tasc_kernel_set_gain")) return s;
  if (!std::isfinite(kp) || kp < 0)
    return fail(TASC_ERROR_INVALID_ARGUMENT,
                "tasc_kernel_set_gain: K_p %g of output '%s' must be finite and >= 0", kp,
                tasc_kernel_name(k, TASC_OUTPUT, output));
  k->kernel->set_gain(output, kp);
  return TASC_OK;
}

tasc_status tasc_kernel_set_output_weight(tasc_kernel* k, int output, double w) {
  if (auto s = check_index(k, output, k ? k->dims.ny : 0, "output", "tasc_kernel_set_output_weight"))
    return s;
  if (!std::isfinite(w) || w < 0)
    return fail(TASC_ERROR_INVALID_ARGUMENT,
                "tasc_kernel_set_output_weight: weight %g must be finite and >= 0", w);
  k->kernel->set_output_weight(output, w);
  return TASC_OK;
}

tasc_status tasc_kernel_set_actuator_weight(tasc_kernel* k, int actuator, double w) {
  if (auto s = check_index(k, actuator, k ? k->dims.na : 0, "actuator", "tasc_kernel_set_actuator_weight"))
    return s;
  if (!std::isfinite(w) || !(w > 0))
    return fail(TASC_ERROR_INVALID_ARGUMENT,
                "tasc_kernel_set_actuator_weight: weight %g must be finite and > 0", w);
  k->kernel->set_actuator_weight(actuator, w);
  return TASC_OK;
}

tasc_status tasc_kernel_set_parameter(tasc_kernel* k, const char* name, double value) {
  if (!k || !name) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_set_parameter: NULL argument");
  for (const auto& p : k->kernel->model().info().parameters) {
    if (std::strcmp(p.name, name) != 0) continue;
    if (!p.tunable)
      return fail(TASC_ERROR_INVALID_ARGUMENT,
                  "tasc_kernel_set_parameter: parameter '%s' of task '%s' is constant", name, task_of(k));
    if (!std::isfinite(value))
      return fail(TASC_ERROR_NON_FINITE, "tasc_kernel_set_parameter: value of '%s' is not finite", name);
    if (value < p.min || value > p.max)
      return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_set_parameter: '%s' = %g is outside [%g, %g]",
                  name, value, p.min, p.max);
    k->kernel->set_parameter(p.index, value);
    return TASC_OK;
  }
  return fail(TASC_ERROR_UNKNOWN_NAME, "task '%s' has no parameter named '%s'", task_of(k), name);
}

tasc_status tasc_kernel_state(const tasc_kernel* k, tasc_state_kind kind, double* out, int n) {
  if (!k || !out) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_state: NULL argument");
  const auto& d = k->dims;
  int need = -1;
  switch (kind) {
    case TASC_STATE_FEATURES: need = d.nf; break;
    case TASC_STATE_UNCERTAINTY: need = d.nu; break;
    case TASC_STATE_OUTPUTS:
    case TASC_STATE_DESIRED_RATES:
    case TASC_STATE_REFERENCE: need = d.ny; break;
    case TASC_STATE_PARAMETERS: need = d.np; break;
  }
  if (need < 0) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_state: unknown state kind %d", kind);
  if (n != need)
    return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_kernel_state: this state has %d entries, the buffer %d",
                need, n);
  switch (kind) {
    case TASC_STATE_FEATURES: k->kernel->feature_estimate(out); break;
    case TASC_STATE_UNCERTAINTY: k->kernel->uncertainty_estimate(out); break;
    case TASC_STATE_OUTPUTS: k->kernel->model_outputs(out); break;
    case TASC_STATE_DESIRED_RATES: k->kernel->desired_rates(out); break;
    case TASC_STATE_REFERENCE: k->kernel->reference(out); break;
    case TASC_STATE_PARAMETERS: k->kernel->parameters(out); break;
  }
  return TASC_OK;
}

// ----- the simulated cell ------------------------------------------------------------------
void tasc_sim_settings_init(tasc_sim_settings* s) {
  if (!s) return;
  const tasc::embed::CellOptions o;
  s->disturbance = o.disturbance;
  s->seed = o.seed;
  s->noise = o.noise;
}

tasc_status tasc_sim_create(const char* task, const tasc_sim_settings* settings, tasc_sim** out) {
  if (!out) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_sim_create: out is NULL");
  *out = nullptr;
  if (!task) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_sim_create: task is NULL");
  return guarded([&] {
    tasc_sim_settings s;
    tasc_sim_settings_init(&s);
    if (settings) s = *settings;
    tasc::embed::CellOptions o;
    o.disturbance = s.disturbance;
    o.seed = s.seed;
    o.noise = s.noise;
    const DynamicTask& t = tasc::embed::find_dynamic_task(task);
    auto sim = std::make_unique<tasc_sim>();
    sim->cell = t.make_cell(o);
    sim->dims = dimensions_of(t.model(), t.na());
    *out = sim.release();
    return TASC_OK;
  });
}

void tasc_sim_destroy(tasc_sim* s) {
  delete s;
}

tasc_status tasc_sim_targets(const tasc_sim* s, double* y) {
  if (!s || !y) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_sim_targets: NULL argument");
  s->cell->targets(y);
  return TASC_OK;
}

tasc_status tasc_sim_read(tasc_sim* s, double* q, double* z, unsigned char* valid) {
  if (!s || !q || !z || !valid) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_sim_read: NULL argument");
  if (!s->cell->read(q, z, valid))
    return fail(TASC_ERROR_RESOLUTION, "tasc_sim_read: the true features cannot be computed at t = %g s",
                s->cell->time());
  return TASC_OK;
}

tasc_status tasc_sim_write(tasc_sim* s, const double* command, double dt) {
  if (!s || !command) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_sim_write: NULL argument");
  if (!all_finite(command, s->dims.na) || !std::isfinite(dt))
    return fail(TASC_ERROR_NON_FINITE, "tasc_sim_write: non-finite command or dt");
  if (!(dt > 0)) return fail(TASC_ERROR_INVALID_ARGUMENT, "tasc_sim_write: dt %g must be > 0", dt);
  if (!s->cell->write_and_advance(command, dt))
    return fail(TASC_ERROR_INTERNAL, "tasc_sim_write: the sim backend refused the command");
  return TASC_OK;
}

double tasc_sim_time(const tasc_sim* s) {
  return s ? s->cell->time() : 0.0;
}

}  // extern "C"
