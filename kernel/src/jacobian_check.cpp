#include <tasc/jacobian_check.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace tasc {

namespace {

double worst(const Eigen::MatrixXd& exact, const Eigen::MatrixXd& fd) {
  double w = 0;
  for (Eigen::Index i = 0; i < exact.rows(); ++i)
    for (Eigen::Index j = 0; j < exact.cols(); ++j) {
      double e = std::abs(exact(i, j) - fd(i, j)) / std::max(1.0, std::abs(fd(i, j)));
      if (!std::isfinite(e)) e = INFINITY;
      w = std::max(w, e);
    }
  return w;
}

}  // namespace

JacobianCheckReport check_jacobians(const TaskModel& task, const JacobianCheckSettings& s) {
  JacobianCheckReport report;
  report.task = task.name();
  const char* names[7] = {"Lq", "Lf", "Lu", "Fq", "Ff", "Hq", "Hf"};
  double block_err[7] = {0, 0, 0, 0, 0, 0, 0};

  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto perturb = [&](Eigen::VectorXd v, double spread) {
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] += spread * unit(rng);
    return v;
  };
  const Eigen::VectorXd P = task.default_parameters();
  TaskEvaluation exact, plus, minus;

  for (int point = 0; point < s.points; ++point) {
    Eigen::VectorXd q = perturb(task.nominal_robot(), s.spread_q);
    Eigen::VectorXd u = perturb(task.nominal_uncertainty(), s.spread_u);
    // Features near the closed loop when the task can resolve them directly, else near nominal.
    Eigen::VectorXd f = task.nominal_feature();
    Eigen::VectorXd fd = f;
    if (task.features_direct(P, q, u, fd)) f = fd;
    f = perturb(f, s.spread_f);
    task.evaluate(P, q, f, u, exact, true);

    // Columns of the stacked value vector [l; y; z] with respect to each coordinate group.
    auto column = [&](Eigen::VectorXd& x, Eigen::Index i, Eigen::VectorXd& dl, Eigen::VectorXd& dy,
                      Eigen::VectorXd& dz) {
      const double x0 = x[i];
      const double h = s.step * std::max(1.0, std::abs(x0));
      x[i] = x0 + h;
      task.evaluate(P, q, f, u, plus, false);
      x[i] = x0 - h;
      task.evaluate(P, q, f, u, minus, false);
      x[i] = x0;
      dl = (plus.l - minus.l) / (2 * h);
      dy = (plus.y - minus.y) / (2 * h);
      dz = (plus.z - minus.z) / (2 * h);
    };
    Eigen::MatrixXd Lq(task.nl(), task.nq()), Lf(task.nl(), task.nf()), Lu(task.nl(), task.nu());
    Eigen::MatrixXd Fq(task.ny(), task.nq()), Ff(task.ny(), task.nf()), Hq(task.nz(), task.nq()),
        Hf(task.nz(), task.nf());
    Eigen::VectorXd dl, dy, dz;
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      column(q, i, dl, dy, dz);
      Lq.col(i) = dl;
      Fq.col(i) = dy;
      Hq.col(i) = dz;
    }
    for (Eigen::Index i = 0; i < f.size(); ++i) {
      column(f, i, dl, dy, dz);
      Lf.col(i) = dl;
      Ff.col(i) = dy;
      Hf.col(i) = dz;
    }
    for (Eigen::Index i = 0; i < u.size(); ++i) {
      column(u, i, dl, dy, dz);
      Lu.col(i) = dl;
    }
    const Eigen::MatrixXd* ex[7] = {&exact.Lq, &exact.Lf, &exact.Lu, &exact.Fq,
                                    &exact.Ff, &exact.Hq, &exact.Hf};
    const Eigen::MatrixXd* nu[7] = {&Lq, &Lf, &Lu, &Fq, &Ff, &Hq, &Hf};
    for (int b = 0; b < 7; ++b) block_err[b] = std::max(block_err[b], worst(*ex[b], *nu[b]));
  }
  report.points = s.points;
  for (int b = 0; b < 7; ++b) {
    report.blocks.push_back({names[b], block_err[b]});
    report.max_rel_error = std::max(report.max_rel_error, block_err[b]);
  }
  return report;
}

}  // namespace tasc
