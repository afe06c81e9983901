// A compiled task behind a dynamic-size interface, for tools that pick a task by name at
// run time (the `tasc` CLI, Python, checks). The real-time kernel uses the fixed-size
// generated Task struct directly; this wrapper allocates and is not for the cycle.
#pragma once

#include <Eigen/Core>
#include <span>
#include <stdexcept>
#include <string>

#include "observability.hpp"
#include "task.hpp"

namespace tasc {

/// Values and dense Jacobians of a task at one point.
struct TaskEvaluation {
  Eigen::VectorXd l, y, z;
  Eigen::MatrixXd Lq, Lf, Lu;  // Lf dense (nl x nf), block diagonal by construction
  Eigen::MatrixXd Fq, Ff, Hq, Hf;
};

class TaskModel {
 public:
  virtual ~TaskModel() = default;
  virtual const TaskInfo& info() const = 0;
  virtual int nq() const = 0;
  virtual int nf() const = 0;
  virtual int nu() const = 0;
  virtual int ny() const = 0;
  virtual int nz() const = 0;
  virtual int np() const = 0;
  int nl() const { return 6 * static_cast<int>(info().loops.size()); }
  std::string name() const { return info().name; }

  virtual Eigen::VectorXd default_parameters() const = 0;
  /// Values only (jacobians = false) or values and every Jacobian block.
  virtual void evaluate(const Eigen::VectorXd& P, const Eigen::VectorXd& q, const Eigen::VectorXd& f,
                        const Eigen::VectorXd& u, TaskEvaluation& out, bool jacobians) const = 0;
  virtual bool features_direct(const Eigen::VectorXd& P, const Eigen::VectorXd& q, const Eigen::VectorXd& u,
                               Eigen::VectorXd& f) const = 0;
  /// Singular values of H_u over `subset` (chi_u indices) at (q, f, u); see observability.hpp.
  virtual ObservabilityReport observability(const Eigen::VectorXd& P, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& f, const Eigen::VectorXd& u,
                                            const std::vector<int>& subset, bool only_valid) const = 0;

  Eigen::VectorXd nominal_robot() const { return nominal(info().robot); }
  Eigen::VectorXd nominal_feature() const { return nominal(info().feature); }
  Eigen::VectorXd nominal_uncertainty() const { return nominal(info().uncertainty); }

 protected:
  static Eigen::VectorXd nominal(std::span<const CoordinateInfo> c) {
    Eigen::VectorXd v(static_cast<Eigen::Index>(c.size()));
    for (size_t i = 0; i < c.size(); ++i) v[static_cast<Eigen::Index>(i)] = c[i].nominal;
    return v;
  }
  void check_size(const Eigen::VectorXd& v, int n, const char* what) const {
    if (v.size() != n)
      throw std::invalid_argument(std::string(what) + " has " + std::to_string(v.size()) +
                                  " entries; task '" + info().name + "' has " + std::to_string(n));
  }
};

template <class Task>
class CompiledTaskModel final : public TaskModel {
 public:
  const TaskInfo& info() const override { return Task::info(); }
  int nq() const override { return Task::nq; }
  int nf() const override { return Task::nf; }
  int nu() const override { return Task::nu; }
  int ny() const override { return Task::ny; }
  int nz() const override { return Task::nz; }
  int np() const override { return Task::np; }
  Eigen::VectorXd default_parameters() const override { return Task::default_parameters(); }

  void evaluate(const Eigen::VectorXd& P, const Eigen::VectorXd& q, const Eigen::VectorXd& f,
                const Eigen::VectorXd& u, TaskEvaluation& out, bool jacobians) const override {
    check_size(P, Task::np, "the tunable-parameter vector");
    check_size(q, Task::nq, "chi_q");
    check_size(f, Task::nf, "chi_f");
    check_size(u, Task::nu, "chi_u");
    const typename Task::VectorP Pf = P;
    const typename Task::VectorQ qf = q;
    const typename Task::VectorF ff = f;
    const typename Task::VectorU uf = u;
    typename Task::VectorL l;
    typename Task::VectorY y;
    typename Task::VectorZ z;
    if (!jacobians) {
      Task::loop_constraints(Pf, qf, ff, uf, l);
      Task::outputs(Pf, qf, ff, y);
      Task::measurements(Pf, qf, ff, z);
    } else {
      typename Task::LoopJacobians J;
      typename Task::OutputJacobians F;
      typename Task::MeasurementJacobians H;
      Task::loop_jacobians(Pf, qf, ff, uf, l, J);
      Task::output_jacobians(Pf, qf, ff, y, F);
      Task::measurement_jacobians(Pf, qf, ff, z, H);
      out.Lq = J.Lq;
      out.Lu = J.Lu;
      out.Lf = Eigen::MatrixXd::Zero(Task::nl, Task::nf);
      for (int i = 0; i < Task::nloops; ++i) out.Lf.block<6, 6>(6 * i, 6 * i) = J.Lf[static_cast<size_t>(i)];
      out.Fq = F.dq;
      out.Ff = F.df;
      out.Hq = H.dq;
      out.Hf = H.df;
    }
    out.l = l;
    out.y = y;
    out.z = z;
  }

  bool features_direct(const Eigen::VectorXd& P, const Eigen::VectorXd& q, const Eigen::VectorXd& u,
                       Eigen::VectorXd& f) const override {
    check_size(P, Task::np, "the tunable-parameter vector");
    check_size(q, Task::nq, "chi_q");
    check_size(u, Task::nu, "chi_u");
    if (f.size() != Task::nf) f = Eigen::VectorXd::Zero(Task::nf);
    typename Task::VectorF ff = f;
    bool ok = Task::features_direct(P, q, u, ff);
    f = ff;
    return ok;
  }

  ObservabilityReport observability(const Eigen::VectorXd& P, const Eigen::VectorXd& q,
                                    const Eigen::VectorXd& f, const Eigen::VectorXd& u,
                                    const std::vector<int>& subset, bool only_valid) const override {
    check_size(P, Task::np, "the tunable-parameter vector");
    check_size(q, Task::nq, "chi_q");
    check_size(f, Task::nf, "chi_f");
    check_size(u, Task::nu, "chi_u");
    for (int k : subset)
      if (k < 0 || k >= Task::nu)
        throw std::invalid_argument("uncertainty index " + std::to_string(k) + " is outside chi_u");
    return tasc::observability<Task>(P, q, f, u, subset, only_valid);
  }
};

/// Every task compiled into this build (generated by the build from tasc_add_task()).
std::span<const TaskModel* const> compiled_tasks();
/// The compiled task named `name`; throws std::invalid_argument listing the known ones.
const TaskModel& find_task(const std::string& name);

}  // namespace tasc
