// The Python module tasc._tasc (re-exported by the package tasc): the compiled tasks, their
// values and Jacobians, chi_f resolution, the controller, the simulated closed loop of
// `tasc run` and a kernel to step cycle by cycle. Arrays out are C-contiguous float64 of
// fixed shapes; arrays in are checked for shape and finiteness, with messages that name
// the argument, the task and the expected shape.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tasc/embed/dynamic_task.hpp>
#include <tasc/loop/simulation.hpp>
#include <tasc/names.hpp>
#include <tasc/task_kernel.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
using tasc::embed::DynamicTask;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// A 1-D array of n finite values, or ValueError naming `what`.
/// numpy's own reading of `obj` must be real numbers: a complex array (or list of complex
/// numbers), strings or objects are a ValueError, not silently converted (forcecast would
/// drop the imaginary part).
void require_real(const py::handle& obj, int n, const std::string& what) {
  py::array any;
  try {
    any = py::array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!any) return;  // the cast below reports what it cannot convert
  const char kind = any.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::value_error(what + ": expected an array of " + std::to_string(n) +
                          " numbers, got an array of dtype " + py::str(any.dtype()).cast<std::string>() +
                          " (not real numbers)");
}

Eigen::VectorXd vector_in(const py::handle& obj, int n, const std::string& what, const std::string& task) {
  require_real(obj, n, what);
  Array a;
  try {
    a = py::cast<Array>(obj);
  } catch (const py::cast_error&) {
    throw py::value_error(what + ": expected an array of " + std::to_string(n) + " numbers");
  } catch (const py::error_already_set&) {  // numpy could not convert it
    throw py::value_error(what + ": expected an array of " + std::to_string(n) + " numbers");
  }
  if (!a) throw py::value_error(what + ": expected an array of " + std::to_string(n) + " numbers");
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(what + " must have shape (" + std::to_string(n) + ",) for task '" + task +
                          "', got shape " + shape_text(a));
  Eigen::VectorXd v(n);
  const double* p = a.data();
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(p[i]))
      throw py::value_error(what + "[" + std::to_string(i) + "] is not finite (" + std::to_string(p[i]) +
                            ")");
    v[i] = p[i];
  }
  return v;
}

py::array_t<double> vector_out(const Eigen::VectorXd& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  double* p = a.mutable_data();
  for (Eigen::Index i = 0; i < v.size(); ++i) p[i] = v[i];
  return a;
}

py::array_t<double> vector_out(const double* v, int n) {
  py::array_t<double> a(static_cast<py::ssize_t>(n));
  std::copy(v, v + n, a.mutable_data());
  return a;
}

/// Row-major (C-contiguous) copy of a column-major Eigen matrix.
py::array_t<double> matrix_out(const Eigen::MatrixXd& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  return a;
}

template <class Span>
std::vector<std::string> names_of(const Span& s) {
  std::vector<std::string> v;
  for (const auto& x : s) v.emplace_back(x.name);
  return v;
}

int index_of(const std::vector<std::string>& names, const std::string& name, const char* what,
             const std::string& task) {
  return tasc::names::find(names, name, task, what);  // std::invalid_argument: ValueError
}

// ----- Task: names, sizes, parameters, evaluation, resolution, controller ---------------------
class PyTask {
 public:
  explicit PyTask(const std::string& name) : t_(&tasc::embed::find_dynamic_task(name)) {
    P_ = model().default_parameters();
  }
  const tasc::TaskModel& model() const { return t_->model(); }
  std::string name() const { return model().name(); }
  const tasc::TaskInfo& info() const { return model().info(); }

  std::vector<std::string> tunable_names() const {
    std::vector<std::string> v(static_cast<size_t>(model().np()));
    for (const auto& p : info().parameters)
      if (p.tunable) v[static_cast<size_t>(p.index)] = p.name;
    return v;
  }

  py::dict sizes() const {
    py::dict d;
    d["q"] = model().nq();
    d["f"] = model().nf();
    d["u"] = model().nu();
    d["y"] = model().ny();
    d["z"] = model().nz();
    d["p"] = model().np();
    d["l"] = model().nl();
    d["a"] = t_->na();
    d["loops"] = static_cast<int>(info().loops.size());
    return d;
  }

  py::dict parameter_table() const {
    py::dict d;
    for (const auto& p : info().parameters) {
      py::dict e;
      e["value"] = p.tunable ? P_[p.index] : p.value;
      e["default"] = p.value;
      e["tunable"] = p.tunable;
      e["unit"] = p.unit;
      e["min"] = p.min;
      e["max"] = p.max;
      d[p.name] = e;
    }
    return d;
  }

  double get_parameter(const std::string& name) const {
    for (const auto& p : info().parameters)
      if (name == p.name) return p.tunable ? P_[p.index] : p.value;
    index_of(tunable_names(), name, "parameter", this->name());
    return 0;
  }

  void set_parameter(const std::string& name, double value) {
    for (const auto& p : info().parameters) {
      if (name != p.name) continue;
      if (!p.tunable)
        throw py::value_error("parameter '" + name + "' of task '" + this->name() +
                              "' is constant (folded into the compiled code); only tunable ones can be set");
      if (!std::isfinite(value)) throw py::value_error("parameter '" + name + "': value is not finite");
      if (value < p.min || value > p.max)
        throw py::value_error("parameter '" + name + "' = " + std::to_string(value) + " is outside [" +
                              std::to_string(p.min) + ", " + std::to_string(p.max) + "]");
      P_[p.index] = value;
      return;
    }
    index_of(tunable_names(), name, "tunable parameter", this->name());
  }

  py::array_t<double> parameters() const { return vector_out(P_); }
  void set_parameters(const py::handle& v) {
    const Eigen::VectorXd P = vector_in(v, model().np(), "parameters", name());
    for (const auto& p : info().parameters)
      if (p.tunable && (P[p.index] < p.min || P[p.index] > p.max))
        throw py::value_error("parameter '" + std::string(p.name) + "' = " + std::to_string(P[p.index]) +
                              " is outside [" + std::to_string(p.min) + ", " + std::to_string(p.max) + "]");
    P_ = P;
  }
  void reset_parameters() { P_ = model().default_parameters(); }

  py::dict evaluate(const py::handle& q, const py::handle& f, const py::handle& u, bool jacobians) const {
    tasc::TaskEvaluation e;
    model().evaluate(P_, vector_in(q, model().nq(), "chi_q", name()),
                     vector_in(f, model().nf(), "chi_f", name()), vector_in(u, model().nu(), "chi_u", name()),
                     e, jacobians);
    py::dict d;
    d["l"] = vector_out(e.l);
    d["y"] = vector_out(e.y);
    d["z"] = vector_out(e.z);
    if (jacobians) {
      d["L_q"] = matrix_out(e.Lq);
      d["L_f"] = matrix_out(e.Lf);
      d["L_u"] = matrix_out(e.Lu);
      d["F_q"] = matrix_out(e.Fq);
      d["F_f"] = matrix_out(e.Ff);
      d["H_q"] = matrix_out(e.Hq);
      d["H_f"] = matrix_out(e.Hf);
    }
    return d;
  }

  py::array_t<double> resolve(const py::handle& q, const py::handle& u, const py::object& f0) const {
    const Eigen::VectorXd qv = vector_in(q, model().nq(), "chi_q", name());
    const Eigen::VectorXd uv = vector_in(u, model().nu(), "chi_u", name());
    Eigen::VectorXd f =
        f0.is_none() ? model().nominal_feature() : vector_in(f0, model().nf(), "chi_f guess", name());
    if (f0.is_none()) model().features_direct(P_, qv, uv, f);
    const tasc::ResolutionResult r = t_->resolve(P_, qv, uv, f);
    if (!r.converged)
      throw std::runtime_error("chi_f of task '" + name() + "' did not resolve: residual max|l| " +
                               std::to_string(r.residual) + " after " + std::to_string(r.iterations) +
                               " iterations");
    return vector_out(f);
  }

  py::dict controller(const py::handle& q, const py::handle& f, const py::handle& u, const py::object& rhs,
                      const py::object& wy, const py::object& wa) const {
    const int ny = model().ny(), na = t_->na();
    const Eigen::VectorXd r =
        rhs.is_none() ? Eigen::VectorXd::Zero(ny) : vector_in(rhs, ny, "ydot_desired", name());
    const Eigen::VectorXd w1 =
        wy.is_none() ? Eigen::VectorXd::Ones(ny) : vector_in(wy, ny, "output_weight", name());
    const Eigen::VectorXd w2 =
        wa.is_none() ? Eigen::VectorXd::Ones(na) : vector_in(wa, na, "actuator_weight", name());
    const auto s = t_->solve(P_, vector_in(q, model().nq(), "chi_q", name()),
                             vector_in(f, model().nf(), "chi_f", name()),
                             vector_in(u, model().nu(), "chi_u", name()), r, w1, w2);
    py::dict d;
    d["A"] = matrix_out(s.A);
    d["B"] = matrix_out(s.B);
    d["S"] = matrix_out(s.S);
    d["qa_dot"] = vector_out(s.qa_dot);
    d["sigma_min"] = s.info.sigma_min;
    d["sigma_max"] = s.info.sigma_max;
    d["damping"] = s.info.damping;
    d["rank"] = s.info.rank;
    return d;
  }

  const DynamicTask& dynamic() const { return *t_; }

 private:
  const DynamicTask* t_;
  Eigen::VectorXd P_;
};

// ----- Kernel: one cycle at a time with user-supplied measurements ------------------------------
class PyKernel {
 public:
  PyKernel(const std::string& task, double gain, const std::vector<std::string>& estimate, double initial_std,
           double measurement_std, double period) {
    const DynamicTask& t = tasc::embed::find_dynamic_task(task);
    tasc::embed::KernelOptions o;
    o.gain = gain;
    o.estimate = estimate;
    o.estimator_initial_std = initial_std;
    o.measurement_std = measurement_std;
    o.period = period;
    k_ = t.make_kernel(o);
    na_ = t.na();
    cmd_.assign(static_cast<size_t>(na_), 0.0);
    valid_.assign(static_cast<size_t>(model().nz()), 0);
    fresh_.assign(static_cast<size_t>(model().nz()), 1);
  }
  const tasc::TaskModel& model() const { return k_->model(); }
  std::string task() const { return model().name(); }

  void start(const py::handle& q, const py::handle& y_ref) {
    const Eigen::VectorXd qv = vector_in(q, model().nq(), "chi_q", task());
    const Eigen::VectorXd y = vector_in(y_ref, model().ny(), "y_ref", task());
    if (!k_->start(qv.data(), y.data()))
      throw std::runtime_error("kernel of task '" + task() + "': chi_f did not resolve at the start chi_q");
    started_ = true;
  }

  /// One flag per measurement into `out` (None: all set), or ValueError naming `what`.
  void flags_in(const py::object& obj, const char* what, std::vector<unsigned char>& out) const {
    const int nz = model().nz();
    if (obj.is_none()) {
      std::fill(out.begin(), out.end(), 1);
      return;
    }
    const auto v = py::cast<py::array_t<bool, py::array::c_style | py::array::forcecast>>(obj);
    if (v.ndim() != 1 || v.shape(0) != nz)
      throw py::value_error(std::string(what) + " must have shape (" + std::to_string(nz) + ",) for task '" +
                            task() + "', got shape " + shape_text(v));
    for (int i = 0; i < nz; ++i) out[static_cast<size_t>(i)] = v.data()[i] ? 1 : 0;
  }

  py::tuple step(const py::handle& q, const py::handle& z, const py::object& valid, double dt,
                 const py::object& age, const py::object& fresh) {
    if (!started_) throw std::runtime_error("kernel: call start(q, y_ref) before step()");
    if (!(dt > 0) || !std::isfinite(dt))
      throw py::value_error("dt must be finite and > 0, got " + std::to_string(dt));
    const Eigen::VectorXd qv = vector_in(q, model().nq(), "chi_q", task());
    const Eigen::VectorXd zv = vector_in(z, model().nz(), "z", task());
    flags_in(valid, "valid", valid_);
    flags_in(fresh, "fresh", fresh_);
    Eigen::VectorXd ages;
    if (!age.is_none()) {
      ages = vector_in(age, model().nz(), "age", task());  // shape, finite
      for (int i = 0; i < model().nz(); ++i)
        if (ages[i] < 0) {
          char b[160];
          std::snprintf(b, sizeof b, "age[%d] (measurement %s) is %g: an age is finite seconds >= 0", i,
                        model().info().measurements[static_cast<size_t>(i)].name, ages[i]);
          throw py::value_error(b);
        }
    }
    const auto r = k_->step_aged(qv.data(), zv.data(), valid_.data(), age.is_none() ? nullptr : ages.data(),
                                 fresh_.data(), dt, cmd_.data());
    py::dict rep;
    rep["faults"] = r.faults;
    rep["latched"] = r.latched;
    rep["resolution_iterations"] = r.resolution_iterations;
    rep["resolution_residual"] = r.resolution_residual;
    rep["estimator_used"] = r.estimator_used;
    rep["active_outputs"] = r.active_outputs;
    rep["sigma_min"] = r.sigma_min;
    rep["damping"] = r.damping;
    rep["stale"] = r.stale;
    return py::make_tuple(vector_out(cmd_.data(), na_), rep);
  }

  int output(const py::object& o) const {
    if (py::isinstance<py::str>(o))
      return index_of(names_of(model().info().outputs), o.cast<std::string>(), "output", task());
    const int i = o.cast<int>();
    if (i < 0 || i >= model().ny())
      throw py::value_error("output index " + std::to_string(i) + " out of range");
    return i;
  }

  void set_reference(const py::handle& y) {
    const Eigen::VectorXd v = vector_in(y, model().ny(), "y_ref", task());
    k_->set_reference(v.data());
  }
  void set_gain(const py::object& o, double kp) {
    if (!(kp >= 0) || !std::isfinite(kp)) throw py::value_error("gain must be finite and >= 0");
    k_->set_gain(output(o), kp);
  }
  void set_output_weight(const py::object& o, double w) {
    if (!(w >= 0) || !std::isfinite(w)) throw py::value_error("output weight must be finite and >= 0");
    k_->set_output_weight(output(o), w);
  }
  void set_actuator_weight(int j, double w) {
    if (j < 0 || j >= na_) throw py::value_error("actuator index " + std::to_string(j) + " out of range");
    if (!(w > 0) || !std::isfinite(w)) throw py::value_error("actuator weight must be finite and > 0");
    k_->set_actuator_weight(j, w);
  }
  void set_parameter(const std::string& name, double value) {
    for (const auto& p : model().info().parameters) {
      if (name != p.name) continue;
      if (!p.tunable) throw py::value_error("parameter '" + name + "' is constant");
      if (!std::isfinite(value) || value < p.min || value > p.max)
        throw py::value_error("parameter '" + name + "' = " + std::to_string(value) +
                              " is not finite or out of range");
      k_->set_parameter(p.index, value);
      return;
    }
    throw py::value_error("task '" + task() + "' has no parameter named '" + name + "'");
  }
  void reset_faults() { k_->reset_faults(); }

  py::array_t<double> state(int which) const {
    const auto& m = model();
    const int n = which == 0 ? m.nf() : which == 1 ? m.nu() : which == 5 ? m.np() : m.ny();
    std::vector<double> v(static_cast<size_t>(n));
    switch (which) {
      case 0: k_->feature_estimate(v.data()); break;
      case 1: k_->uncertainty_estimate(v.data()); break;
      case 2: k_->model_outputs(v.data()); break;
      case 3: k_->desired_rates(v.data()); break;
      case 4: k_->reference(v.data()); break;
      default: k_->parameters(v.data()); break;
    }
    return vector_out(v.data(), n);
  }
  std::vector<int> estimated() const { return {k_->estimated().begin(), k_->estimated().end()}; }
  std::uint32_t latched() const { return k_->latched_faults(); }

 private:
  std::unique_ptr<tasc::embed::KernelInstance> k_;
  int na_ = 0;
  std::vector<double> cmd_;
  std::vector<unsigned char> valid_, fresh_;
  bool started_ = false;
};

// ----- SimulatedCell -----------------------------------------------------------------------------
class PyCell {
 public:
  PyCell(const std::string& task, double disturbance, std::uint64_t seed, double noise) {
    const DynamicTask& t = tasc::embed::find_dynamic_task(task);
    tasc::embed::CellOptions o;
    o.disturbance = disturbance;
    o.seed = seed;
    o.noise = noise;
    c_ = t.make_cell(o);
    na_ = t.na();
  }
  const tasc::TaskModel& model() const { return c_->model(); }
  py::tuple read() {
    std::vector<double> q(static_cast<size_t>(model().nq())), z(static_cast<size_t>(model().nz()));
    std::vector<unsigned char> v(static_cast<size_t>(model().nz()));
    if (!c_->read(q.data(), z.data(), v.data()))
      throw std::runtime_error("simulated cell: the true features cannot be computed");
    py::array_t<bool> valid(static_cast<py::ssize_t>(v.size()));
    for (size_t i = 0; i < v.size(); ++i) valid.mutable_data()[i] = v[i] != 0;
    return py::make_tuple(vector_out(q.data(), model().nq()), vector_out(z.data(), model().nz()), valid);
  }
  void write(const py::handle& cmd, double dt) {
    const Eigen::VectorXd c = vector_in(cmd, na_, "command", model().name());
    if (!(dt > 0) || !std::isfinite(dt)) throw py::value_error("dt must be finite and > 0");
    if (!c_->write_and_advance(c.data(), dt))
      throw std::runtime_error("simulated cell: the sim backend refused");
  }
  py::array_t<double> targets() const {
    std::vector<double> y(static_cast<size_t>(model().ny()));
    c_->targets(y.data());
    return vector_out(y.data(), model().ny());
  }
  py::array_t<double> true_uncertainty() const {
    std::vector<double> u(static_cast<size_t>(model().nu()));
    c_->true_uncertainty(u.data());
    return vector_out(u.data(), model().nu());
  }
  double time() const { return c_->time(); }

 private:
  std::unique_ptr<tasc::embed::SimulatedCell> c_;
  int na_ = 0;
};

// ----- the closed loop of `tasc run` ----------------------------------------------------------------
py::dict result_dict(const tasc::loop::RunResult& r) {
  py::dict d;
  d["task"] = r.task;
  d["converged"] = r.converged;
  d["seconds"] = r.seconds;
  d["cycles"] = r.cycles;
  d["faults"] = r.faults;
  d["max_loop_residual"] = r.max_loop_residual;
  d["max_true_loop_residual"] = r.max_true_loop_residual;
  py::list outputs;
  for (const auto& o : r.outputs) {
    py::dict e;
    e["name"] = o.name;
    e["unit"] = o.unit;
    e["reference"] = o.reference;
    e["final"] = o.final;
    e["error"] = o.error;
    e["tolerance"] = o.tolerance;
    e["converged"] = o.converged;
    e["time_to_converge"] = o.time_to_converge >= 0 ? py::object(py::float_(o.time_to_converge)) : py::none();
    outputs.append(e);
  }
  d["outputs"] = outputs;
  py::list est;
  for (size_t i = 0; i < r.estimated.size(); ++i) {
    py::dict e;
    e["name"] = r.estimated[i];
    e["estimate"] = r.estimate_final[i];
    e["true"] = r.estimate_true[i];
    est.append(e);
  }
  d["estimated"] = est;
  d["columns"] = r.columns;
  const auto rows = static_cast<py::ssize_t>(r.rows()), cols = static_cast<py::ssize_t>(r.columns.size());
  py::array_t<double> data({rows, cols});
  std::copy(r.data.begin(), r.data.end(), data.mutable_data());
  d["data"] = data;
  d["json"] = tasc::loop::summary_json(r);
  d["text"] = tasc::loop::summary_text(r);
  return d;
}

py::dict run(const std::string& task, double seconds, double rate, double log_rate, double disturbance,
             std::uint64_t seed, const std::vector<std::string>& estimate, double noise,
             const std::map<std::string, double>& teach, const std::map<std::string, double>& gains,
             const std::map<std::string, double>& uncertainty, const std::vector<double>& start_offset,
             const std::vector<std::tuple<std::vector<std::string>, double, double>>& blackouts,
             const std::vector<std::tuple<std::vector<std::string>, double, double>>& sensor_timing,
             const std::map<std::string, double>& limits,
             const std::map<std::string, std::map<std::string, double>>& actuator_limits) {
  tasc::loop::RunSettings s;
  // The command limits: by kind (the cell file's `limits:` keys), then per actuator.
  for (const auto& [key, v] : limits) {
    double* field = key == "joint_velocity"       ? &s.limits.joint_velocity
                    : key == "joint_acceleration" ? &s.limits.joint_acceleration
                    : key == "wheel_velocity"     ? &s.limits.wheel_velocity
                    : key == "wheel_acceleration" ? &s.limits.wheel_acceleration
                                                  : nullptr;
    if (!field)
      throw py::value_error(
          "run: limits: unknown key '" + key +
          "' (known: joint_velocity, joint_acceleration, wheel_velocity, wheel_acceleration)");
    *field = v;
  }
  for (const auto& [name, l] : actuator_limits)
    for (const auto& [key, v] : l) {
      if (key != "velocity" && key != "acceleration")
        throw py::value_error("run: actuator_limits " + name + ": unknown key '" + key +
                              "' (known: velocity, acceleration)");
      (key == "velocity" ? s.limits.actuators[name].velocity : s.limits.actuators[name].acceleration) = v;
    }
  s.task = task;
  s.seconds = seconds;
  s.rate = rate;
  s.log_rate = log_rate;
  s.disturbance = disturbance;
  s.seed = seed;
  s.estimate = estimate;
  s.noise = noise;
  s.teach = teach;
  s.gains = gains;
  s.uncertainty = uncertainty;
  s.start_offset = start_offset;
  for (const auto& [names, from, to] : blackouts) {
    if (!(to >= from)) throw py::value_error("blackout: 'to' must not be before 'from'");
    s.blackouts.push_back({names, from, to});
  }
  for (const auto& [names, frame_rate, latency] : sensor_timing)
    s.sensor_timing.push_back({names, frame_rate, latency});
  for (double v : {seconds, rate, log_rate, disturbance, noise})
    if (!std::isfinite(v)) throw py::value_error("run: settings must be finite numbers");
  s.realtime = false;  // simulated time as fast as possible (`tasc run --fast`)
  tasc::loop::RunResult r;
  {
    py::gil_scoped_release release;
    r = tasc::loop::run_simulation(s);
  }
  return result_dict(r);
}

}  // namespace

PYBIND11_MODULE(_tasc, m) {
  m.doc() = "tasc: constraint-based robot task specification (compiled tasks, kernel, simulated loop)";
  m.attr("__version__") = TASC_VERSION;

  m.def(
      "tasks",
      [] {
        std::vector<std::string> v;
        for (const auto* t : tasc::embed::dynamic_tasks()) v.push_back(t->model().name());
        return v;
      },
      "Names of the compiled tasks.");

  py::class_<PyTask>(m, "Task", "A compiled task: names, sizes, tunable parameters, values and Jacobians.")
      .def(py::init<const std::string&>(), py::arg("name"))
      .def_property_readonly("name", &PyTask::name)
      .def_property_readonly("description", [](const PyTask& t) { return std::string(t.info().description); })
      .def_property_readonly("sizes", &PyTask::sizes,
                             "sizes: q, f, u, y, z, p (tunable), l, a (actuators), loops")
      .def_property_readonly("robot_names", [](const PyTask& t) { return names_of(t.info().robot); })
      .def_property_readonly("feature_names", [](const PyTask& t) { return names_of(t.info().feature); })
      .def_property_readonly("uncertainty_names",
                             [](const PyTask& t) { return names_of(t.info().uncertainty); })
      .def_property_readonly("output_names", [](const PyTask& t) { return names_of(t.info().outputs); })
      .def_property_readonly("measurement_names",
                             [](const PyTask& t) { return names_of(t.info().measurements); })
      .def_property_readonly("loop_names", [](const PyTask& t) { return names_of(t.info().loops); })
      .def_property_readonly("parameter_names", &PyTask::tunable_names, "tunable parameters, in vector order")
      .def_property_readonly("parameter_table", &PyTask::parameter_table,
                             "every parameter: value, unit, bounds")
      .def_property_readonly("output_tolerances",
                             [](const PyTask& t) {
                               std::vector<double> v;
                               for (const auto& o : t.info().outputs) v.push_back(o.tolerance);
                               return v;
                             })
      .def_property_readonly("nominal_q",
                             [](const PyTask& t) { return vector_out(t.model().nominal_robot()); })
      .def_property_readonly("nominal_f",
                             [](const PyTask& t) { return vector_out(t.model().nominal_feature()); })
      .def_property_readonly("nominal_u",
                             [](const PyTask& t) { return vector_out(t.model().nominal_uncertainty()); })
      .def_property("parameters", &PyTask::parameters, &PyTask::set_parameters,
                    "tunable parameter vector (copy)")
      .def("parameter", &PyTask::get_parameter, py::arg("name"))
      .def("set_parameter", &PyTask::set_parameter, py::arg("name"), py::arg("value"))
      .def("reset_parameters", &PyTask::reset_parameters)
      .def("evaluate", &PyTask::evaluate, py::arg("q"), py::arg("f"), py::arg("u"),
           py::arg("jacobians") = true,
           "l, y, z and (jacobians=True) L_q, L_f, L_u, F_q, F_f, H_q, H_f as a dict of numpy arrays")
      .def("resolve_features", &PyTask::resolve, py::arg("q"), py::arg("u"), py::arg("f0") = py::none(),
           "chi_f with l(chi_q, chi_f, chi_u) = 0 (Newton from f0, default the direct solution)")
      .def("controller", &PyTask::controller, py::arg("q"), py::arg("f"), py::arg("u"),
           py::arg("ydot") = py::none(), py::arg("output_weight") = py::none(),
           py::arg("actuator_weight") = py::none(),
           "A, B, S and one weighted damped least-squares solve (A S) qa_dot = ydot")
      .def("__repr__", [](const PyTask& t) { return "<tasc.Task '" + t.name() + "'>"; });

  py::class_<PyKernel>(m, "Kernel", "The real-time kernel of a compiled task, stepped cycle by cycle.")
      .def(
          py::init<const std::string&, double, const std::vector<std::string>&, double, double, double>(),
          py::arg("task"), py::arg("gain") = 2.0, py::arg("estimate") = std::vector<std::string>{"default"},
          py::arg("estimator_initial_std") = 0.02, py::arg("measurement_std") = 0.1, py::arg("period") = 1e-3,
          "period: the nominal period in s; a step with dt above 10 periods is a fault (kernel.FAULT_PERIOD)")
      .def_property_readonly("task", &PyKernel::task)
      .def("start", &PyKernel::start, py::arg("q"), py::arg("y_ref"))
      .def("step", &PyKernel::step, py::arg("q"), py::arg("z"), py::arg("valid") = py::none(), py::arg("dt"),
           py::arg("age") = py::none(), py::arg("fresh") = py::none(),
           "one cycle; returns (commands, report). valid: per measurement (None: all); age: s per "
           "measurement, finite and >= 0 (None: all 0); fresh: per measurement, a new sample (None: all). "
           "A valid reading older than the kernel's max measurement age (0.2 s) or its history is not "
           "used: report['stale'] counts them")
      .def("set_reference", &PyKernel::set_reference, py::arg("y_ref"))
      .def("set_gain", &PyKernel::set_gain, py::arg("output"), py::arg("kp"))
      .def("set_output_weight", &PyKernel::set_output_weight, py::arg("output"), py::arg("weight"))
      .def("set_actuator_weight", &PyKernel::set_actuator_weight, py::arg("actuator"), py::arg("weight"))
      .def("set_parameter", &PyKernel::set_parameter, py::arg("name"), py::arg("value"))
      .def("reset_faults", &PyKernel::reset_faults)
      .def_property_readonly("feature_estimate", [](const PyKernel& k) { return k.state(0); })
      .def_property_readonly("uncertainty_estimate", [](const PyKernel& k) { return k.state(1); })
      .def_property_readonly("model_outputs", [](const PyKernel& k) { return k.state(2); })
      .def_property_readonly("desired_rates", [](const PyKernel& k) { return k.state(3); })
      .def_property_readonly("reference", [](const PyKernel& k) { return k.state(4); })
      .def_property_readonly("parameters", [](const PyKernel& k) { return k.state(5); })
      .def_property_readonly("estimated", &PyKernel::estimated)
      .def_property_readonly("latched_faults", &PyKernel::latched);

  py::class_<PyCell>(
      m, "SimulatedCell",
      "The simulated robot (hal sim backend) and the task's sensors in a disturbed true world.")
      .def(py::init<const std::string&, double, std::uint64_t, double>(), py::arg("task"),
           py::arg("disturbance") = 0.005, py::arg("seed") = 1, py::arg("noise") = 0.0)
      .def("read", &PyCell::read, "(q, z, valid) now")
      .def("write", &PyCell::write, py::arg("command"), py::arg("dt"))
      .def_property_readonly("targets", &PyCell::targets)
      .def_property_readonly("true_uncertainty", &PyCell::true_uncertainty)
      .def_property_readonly("time", &PyCell::time);

  m.def("_run", &run, py::arg("task"), py::arg("seconds"), py::arg("rate"), py::arg("log_rate"),
        py::arg("disturbance"), py::arg("seed"), py::arg("estimate"), py::arg("noise"), py::arg("teach"),
        py::arg("gains"), py::arg("uncertainty"), py::arg("start_offset"), py::arg("blackouts"),
        py::arg("sensor_timing"), py::arg("limits"), py::arg("actuator_limits"));

  m.attr("FAULT_NON_FINITE_INPUT") = static_cast<int>(tasc::kFaultNonFiniteInput);
  m.attr("FAULT_IMPLAUSIBLE_MEASUREMENT") = static_cast<int>(tasc::kFaultImplausibleMeasurement);
  m.attr("FAULT_RESOLUTION") = static_cast<int>(tasc::kFaultResolution);
  m.attr("FAULT_SINGULAR_LOOP") = static_cast<int>(tasc::kFaultSingularLoop);
  m.attr("FAULT_NON_FINITE_COMMAND") = static_cast<int>(tasc::kFaultNonFiniteCommand);
  m.attr("FAULT_PERIOD") = static_cast<int>(tasc::kFaultPeriod);
  m.attr("FAULT_IMPLAUSIBLE_ROBOT_STATE") = static_cast<int>(tasc::kFaultImplausibleRobotState);
}
