// The compiled tasks' exact Jacobians against central finite differences, their structure
// (block-diagonal L_f, outputs independent of chi_u), the fixed-size API against the
// TaskModel wrapper, and the RoSta task's sizes and output order (the seed's h list).
#include <gtest/gtest.h>
#include <rosta/rosta.hpp>
#include <tasc/jacobian_check.hpp>
#include <tasc/observability.hpp>
#include <tasc/task_model.hpp>
#include <tripod_laser/tripod_laser.hpp>

#include <Eigen/SVD>
#include <cstdio>
#include <cstring>
#include <new>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "support/task_test_util.hpp"

namespace {

using tasc::TaskEvaluation;
using tasc::TaskModel;

constexpr double kTolerance = 1e-6;

std::vector<const TaskModel*> all_tasks() {
  auto span = tasc::compiled_tasks();
  return {span.begin(), span.end()};
}

Eigen::VectorXd perturbed(Eigen::VectorXd v, double spread, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] += spread * unit(rng);
  return v;
}

/// A random configuration near the nominal one with chi_f near the closed loop.
struct Point {
  Eigen::VectorXd P, q, f, u;
};
Point random_point(const TaskModel& task, std::mt19937_64& rng, double spread_f = 0.02) {
  Point x;
  x.P = task.default_parameters();
  x.q = perturbed(task.nominal_robot(), 0.05, rng);
  x.u = perturbed(task.nominal_uncertainty(), 0.01, rng);
  x.f = task.nominal_feature();
  EXPECT_TRUE(task.features_direct(x.P, x.q, x.u, x.f)) << task.name();
  x.f = perturbed(x.f, spread_f, rng);
  return x;
}

TEST(TaskRegistry, HasAtLeastTheTwoShippedTasks) {
  const auto tasks = all_tasks();
  ASSERT_GE(tasks.size(), 2u);
  std::set<std::string> names;
  for (const TaskModel* t : tasks) names.insert(t->name());
  EXPECT_EQ(names.size(), tasks.size()) << "task names are unique";
  EXPECT_TRUE(names.count("rosta"));
  EXPECT_TRUE(names.count("tripod_laser"));
  EXPECT_EQ(&tasc::find_task("rosta"), &tasc::find_task("rosta"));
  EXPECT_EQ(tasc::find_task("tripod_laser").name(), "tripod_laser");
}

TEST(TaskRegistry, UnknownTaskNamesTheKnownOnes) {
  try {
    tasc::find_task("nosuchtask");
    FAIL() << "find_task accepted an unknown name";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("nosuchtask"), std::string::npos) << what;
    for (const TaskModel* t : all_tasks()) EXPECT_NE(what.find(t->name()), std::string::npos) << what;
  }
}

TEST(TaskJacobians, ExactAgreeWithFiniteDifferencesForEveryTask) {
  const auto tasks = all_tasks();
  ASSERT_GE(tasks.size(), 2u);
  for (const TaskModel* task : tasks) {
    SCOPED_TRACE(task->name());
    tasc::JacobianCheckSettings s;
    s.points = 1000;
    s.seed = 7;
    const tasc::JacobianCheckReport r = tasc::check_jacobians(*task, s);
    EXPECT_EQ(r.task, task->name());
    EXPECT_EQ(r.points, 1000);
    ASSERT_EQ(r.blocks.size(), 7u);
    const char* expected_blocks[7] = {"Lq", "Lf", "Lu", "Fq", "Ff", "Hq", "Hf"};
    std::printf("task %-14s %d points, max_rel_error %.3e:", r.task.c_str(), r.points, r.max_rel_error);
    double worst = 0;
    for (size_t b = 0; b < r.blocks.size(); ++b) {
      EXPECT_EQ(r.blocks[b].block, expected_blocks[b]);
      EXPECT_LE(r.blocks[b].max_rel_error, kTolerance) << "block " << r.blocks[b].block;
      worst = std::max(worst, r.blocks[b].max_rel_error);
      std::printf("  %s %.2e", r.blocks[b].block.c_str(), r.blocks[b].max_rel_error);
      ::testing::Test::RecordProperty(r.task + "." + r.blocks[b].block,
                                      std::to_string(r.blocks[b].max_rel_error));
    }
    std::printf("\n");
    EXPECT_EQ(r.max_rel_error, worst);
    EXPECT_LE(r.max_rel_error, kTolerance);
  }
}

/// Delegates to a real task but corrupts one entry of one Jacobian block.
class CorruptedTask final : public TaskModel {
 public:
  CorruptedTask(const TaskModel& real, int block) : real_(real), block_(block) {}
  const tasc::TaskInfo& info() const override { return real_.info(); }
  int nq() const override { return real_.nq(); }
  int nf() const override { return real_.nf(); }
  int nu() const override { return real_.nu(); }
  int ny() const override { return real_.ny(); }
  int nz() const override { return real_.nz(); }
  int np() const override { return real_.np(); }
  Eigen::VectorXd default_parameters() const override { return real_.default_parameters(); }
  void evaluate(const Eigen::VectorXd& P, const Eigen::VectorXd& q, const Eigen::VectorXd& f,
                const Eigen::VectorXd& u, TaskEvaluation& out, bool jacobians) const override {
    real_.evaluate(P, q, f, u, out, jacobians);
    if (!jacobians) return;
    Eigen::MatrixXd* blocks[7] = {&out.Lq, &out.Lf, &out.Lu, &out.Fq, &out.Ff, &out.Hq, &out.Hf};
    (*blocks[block_])(0, 0) += 1e-3;
  }
  bool features_direct(const Eigen::VectorXd& P, const Eigen::VectorXd& q, const Eigen::VectorXd& u,
                       Eigen::VectorXd& f) const override {
    return real_.features_direct(P, q, u, f);
  }
  // Not used by check_jacobians. Deliberately without `override`: it implements the
  // interface's observability() where TaskModel declares it and is harmless where not.
  tasc::ObservabilityReport observability(const Eigen::VectorXd&, const Eigen::VectorXd&,
                                          const Eigen::VectorXd&, const Eigen::VectorXd&,
                                          const std::vector<int>&, bool) const {
    return {};
  }

 private:
  const TaskModel& real_;
  int block_;
};

TEST(TaskJacobians, CheckerDetectsAWrongEntryInEachBlock) {
  const TaskModel& rosta = tasc::find_task("rosta");
  for (int block = 0; block < 7; ++block) {
    CorruptedTask bad(rosta, block);
    tasc::JacobianCheckSettings s;
    s.points = 3;
    const tasc::JacobianCheckReport r = tasc::check_jacobians(bad, s);
    ASSERT_EQ(r.blocks.size(), 7u);
    EXPECT_GT(r.blocks[static_cast<size_t>(block)].max_rel_error, 1e-4)
        << r.blocks[static_cast<size_t>(block)].block;
    EXPECT_GT(r.max_rel_error, kTolerance);
    for (int other = 0; other < 7; ++other)
      if (other != block) {
        EXPECT_LE(r.blocks[static_cast<size_t>(other)].max_rel_error, kTolerance);
      }
  }
}

TEST(TaskStructure, FeatureJacobianIsBlockDiagonal) {
  // Structural: moving a feature coordinate of loop j leaves every other loop's rows
  // bit-for-bit unchanged, and the exact L_f has nothing outside the 6x6 blocks.
  std::mt19937_64 rng(11);
  for (const TaskModel* task : all_tasks()) {
    SCOPED_TRACE(task->name());
    const int nloops = static_cast<int>(task->info().loops.size());
    ASSERT_EQ(task->nf(), 6 * nloops);
    ASSERT_EQ(task->nl(), 6 * nloops);
    for (int point = 0; point < 100; ++point) {
      const Point x = random_point(*task, rng);
      TaskEvaluation base, moved;
      task->evaluate(x.P, x.q, x.f, x.u, base, true);
      for (int j = 0; j < task->nf(); ++j) {
        Eigen::VectorXd f = x.f;
        f[j] += 1e-3;
        task->evaluate(x.P, x.q, f, x.u, moved, false);
        const int loop_of_j = j / 6;
        for (int i = 0; i < task->nl(); ++i) {
          if (i / 6 == loop_of_j) continue;
          ASSERT_EQ(moved.l[i], base.l[i]) << "l[" << i << "] moves with chi_f[" << j << "]";
          ASSERT_EQ(base.Lf(i, j), 0.0) << "L_f(" << i << ", " << j << ") outside the loop blocks";
        }
      }
    }
    // The loops' own blocks are regular near the closed loop (Newton on chi_f works).
    for (int point = 0; point < 100; ++point) {
      const Point x = random_point(*task, rng, 0.0);
      TaskEvaluation e;
      task->evaluate(x.P, x.q, x.f, x.u, e, true);
      for (int b = 0; b < nloops; ++b) {
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(e.Lf.block(6 * b, 6 * b, 6, 6));
        EXPECT_GT(svd.singularValues().minCoeff(), 1e-3)
            << "loop " << task->info().loops[static_cast<size_t>(b)].name;
      }
    }
  }
}

TEST(TaskStructure, LoopInfoDescribesTheBlocks) {
  for (const TaskModel* task : all_tasks()) {
    SCOPED_TRACE(task->name());
    const auto& info = task->info();
    int i = 0;
    for (const auto& loop : info.loops) {
      EXPECT_EQ(loop.row, 6 * i);
      EXPECT_EQ(loop.feature_offset, 6 * i);
      EXPECT_TRUE(loop.direct) << loop.name;
      EXPECT_EQ(std::string(info.feature_groups[static_cast<size_t>(i)].name), loop.feature_group);
      EXPECT_EQ(info.feature_groups[static_cast<size_t>(i)].size, 6);
      EXPECT_NE(std::string(loop.chain).find("world"), std::string::npos);
      ++i;
    }
  }
}

TEST(TaskStructure, OutputsAndMeasurementsDoNotDependOnUncertainties) {
  std::mt19937_64 rng(12);
  for (const TaskModel* task : all_tasks()) {
    SCOPED_TRACE(task->name());
    for (int point = 0; point < 200; ++point) {
      const Point x = random_point(*task, rng);
      const Eigen::VectorXd u2 = perturbed(x.u, 0.05, rng);
      TaskEvaluation a, b;
      task->evaluate(x.P, x.q, x.f, x.u, a, true);
      task->evaluate(x.P, x.q, x.f, u2, b, true);
      ASSERT_EQ(a.y, b.y);
      ASSERT_EQ(a.z, b.z);
      ASSERT_EQ(a.Fq, b.Fq);
      ASSERT_EQ(a.Ff, b.Ff);
      ASSERT_EQ(a.Hq, b.Hq);
      ASSERT_EQ(a.Hf, b.Hf);
      // ... while the loops do see chi_u (otherwise this test would prove nothing).
      ASSERT_GT((a.l - b.l).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

/// The fixed-size generated API against the TaskModel wrapper, bit for bit.
template <class Task>
void expect_fixed_api_matches_wrapper(const char* name) {
  SCOPED_TRACE(name);
  const TaskModel& model = tasc::find_task(name);
  ASSERT_EQ(model.nq(), Task::nq);
  ASSERT_EQ(model.nf(), Task::nf);
  ASSERT_EQ(model.nu(), Task::nu);
  ASSERT_EQ(model.ny(), Task::ny);
  ASSERT_EQ(model.nz(), Task::nz);
  ASSERT_EQ(model.np(), Task::np);
  ASSERT_EQ(model.nl(), Task::nl);
  ASSERT_EQ(&model.info(), &Task::info());
  ASSERT_EQ(std::string(Task::name), name);
  const typename Task::VectorP P = Task::default_parameters();
  ASSERT_EQ(Eigen::VectorXd(P), model.default_parameters());
  ASSERT_EQ(Eigen::VectorXd(tasc::test::nominal_q<Task>()), model.nominal_robot());

  std::mt19937_64 rng(13);
  for (int point = 0; point < 200; ++point) {
    const typename Task::VectorQ q = tasc::test::perturbed(tasc::test::nominal_q<Task>(), 0.05, rng);
    const typename Task::VectorU u = tasc::test::perturbed(tasc::test::nominal_u<Task>(), 0.01, rng);
    typename Task::VectorF f = tasc::test::nominal_f<Task>();
    ASSERT_TRUE(Task::features_direct(P, q, u, f));
    Eigen::VectorXd fw = Eigen::VectorXd(tasc::test::nominal_f<Task>());
    ASSERT_TRUE(model.features_direct(Eigen::VectorXd(P), Eigen::VectorXd(q), Eigen::VectorXd(u), fw));
    ASSERT_EQ(fw, Eigen::VectorXd(f));
    f = tasc::test::perturbed(f, 0.02, rng);

    typename Task::VectorL l, l_full, l_feat;
    typename Task::LoopJacobians J;
    typename Task::FeatureBlocks Lf;  // zero on construction: no setZero() here on purpose
    typename Task::VectorY y, y_full;
    typename Task::OutputJacobians F;
    typename Task::VectorZ z, z_full;
    typename Task::MeasurementJacobians H;
    Task::loop_constraints(P, q, f, u, l);
    Task::loop_jacobians(P, q, f, u, l_full, J);
    Task::feature_jacobians(P, q, f, u, l_feat, Lf);
    Task::outputs(P, q, f, y);
    Task::output_jacobians(P, q, f, y_full, F);
    Task::measurements(P, q, f, z);
    Task::measurement_jacobians(P, q, f, z_full, H);
    ASSERT_EQ(l, l_full);
    ASSERT_EQ(l, l_feat);
    ASSERT_EQ(y, y_full);
    ASSERT_EQ(z, z_full);
    for (int b = 0; b < Task::nloops; ++b)
      ASSERT_EQ(Lf[static_cast<size_t>(b)], J.Lf[static_cast<size_t>(b)]);

    TaskEvaluation e;
    model.evaluate(Eigen::VectorXd(P), Eigen::VectorXd(q), Eigen::VectorXd(f), Eigen::VectorXd(u), e, true);
    ASSERT_EQ(e.l, Eigen::VectorXd(l));
    ASSERT_EQ(e.y, Eigen::VectorXd(y));
    ASSERT_EQ(e.z, Eigen::VectorXd(z));
    ASSERT_EQ(e.Lq, Eigen::MatrixXd(J.Lq));
    ASSERT_EQ(e.Lu, Eigen::MatrixXd(J.Lu));
    ASSERT_EQ(e.Fq, Eigen::MatrixXd(F.dq));
    ASSERT_EQ(e.Ff, Eigen::MatrixXd(F.df));
    ASSERT_EQ(e.Hq, Eigen::MatrixXd(H.dq));
    ASSERT_EQ(e.Hf, Eigen::MatrixXd(H.df));
    ASSERT_EQ(e.Lf.rows(), Task::nl);
    ASSERT_EQ(e.Lf.cols(), Task::nf);
    for (int b = 0; b < Task::nloops; ++b)
      ASSERT_EQ(Eigen::MatrixXd(e.Lf.block(6 * b, 6 * b, 6, 6)),
                Eigen::MatrixXd(J.Lf[static_cast<size_t>(b)]));

    // Values only: the same numbers.
    TaskEvaluation v;
    model.evaluate(Eigen::VectorXd(P), Eigen::VectorXd(q), Eigen::VectorXd(f), Eigen::VectorXd(u), v, false);
    ASSERT_EQ(v.l, e.l);
    ASSERT_EQ(v.y, e.y);
    ASSERT_EQ(v.z, e.z);
  }
}

/// Constructs T in memory filled with NaN bytes, as a stack or heap slot may hold.
template <class T, class Check>
void in_dirty_memory(const Check& check) {
  alignas(T) unsigned char buffer[sizeof(T)];
  std::memset(buffer, 0xff, sizeof buffer);
  T* object = new (buffer) T;
  check(*object);
  object->~T();
}

template <class Task>
void expect_containers_zero_on_construction() {
  SCOPED_TRACE(Task::name);
  in_dirty_memory<typename Task::FeatureBlocks>([](const typename Task::FeatureBlocks& Lf) {
    for (const auto& b : Lf) EXPECT_TRUE((b.array() == 0).all());
  });
  in_dirty_memory<typename Task::LoopJacobians>([](const typename Task::LoopJacobians& J) {
    EXPECT_TRUE((J.Lq.array() == 0).all());
    EXPECT_TRUE((J.Lu.array() == 0).all());
    for (const auto& b : J.Lf) EXPECT_TRUE((b.array() == 0).all());
  });
  in_dirty_memory<typename Task::OutputJacobians>([](const typename Task::OutputJacobians& F) {
    EXPECT_TRUE((F.dq.array() == 0).all());
    EXPECT_TRUE((F.df.array() == 0).all());
  });
  in_dirty_memory<typename Task::MeasurementJacobians>([](const typename Task::MeasurementJacobians& H) {
    EXPECT_TRUE((H.dq.array() == 0).all());
    EXPECT_TRUE((H.df.array() == 0).all());
  });
  // feature_jacobians() into such a container gives exactly loop_jacobians()' L_f blocks.
  const typename Task::VectorP P = Task::default_parameters();
  const typename Task::VectorQ q = tasc::test::nominal_q<Task>();
  const typename Task::VectorU u = tasc::test::nominal_u<Task>();
  typename Task::VectorF f = tasc::test::nominal_f<Task>();
  ASSERT_TRUE(Task::features_direct(P, q, u, f));
  typename Task::VectorL l;
  typename Task::LoopJacobians J;
  Task::loop_jacobians(P, q, f, u, l, J);
  in_dirty_memory<typename Task::FeatureBlocks>([&](typename Task::FeatureBlocks& Lf) {
    Task::feature_jacobians(P, q, f, u, l, Lf);
    for (int b = 0; b < Task::nloops; ++b)
      EXPECT_EQ(Lf[static_cast<size_t>(b)], J.Lf[static_cast<size_t>(b)]);
  });
}

TEST(TaskApi, JacobianContainersAreZeroOnConstruction) {
  // The generated code writes only the structurally non-zero entries (task.hpp).
  expect_containers_zero_on_construction<tasc::tasks::rosta::Task>();
  expect_containers_zero_on_construction<tasc::tasks::tripod_laser::Task>();
}

TEST(TaskApi, FixedSizeApiAgreesWithTaskModel) {
  expect_fixed_api_matches_wrapper<tasc::tasks::rosta::Task>("rosta");
  expect_fixed_api_matches_wrapper<tasc::tasks::tripod_laser::Task>("tripod_laser");
}

TEST(TaskApi, WrapperRejectsWrongSizes) {
  const TaskModel& task = tasc::find_task("rosta");
  TaskEvaluation e;
  const Eigen::VectorXd P = task.default_parameters(), q = task.nominal_robot(), f = task.nominal_feature(),
                        u = task.nominal_uncertainty();
  EXPECT_THROW(task.evaluate(P, Eigen::VectorXd::Zero(8), f, u, e, false), std::invalid_argument);
  EXPECT_THROW(task.evaluate(P, q, Eigen::VectorXd::Zero(23), u, e, false), std::invalid_argument);
  EXPECT_THROW(task.evaluate(P, q, f, Eigen::VectorXd::Zero(31), e, false), std::invalid_argument);
  EXPECT_THROW(task.evaluate(Eigen::VectorXd::Zero(1), q, f, u, e, false), std::invalid_argument);
  EXPECT_NO_THROW(task.evaluate(P, q, f, u, e, false));
}

std::vector<std::string> names_of(std::span<const tasc::EquationInfo> eqs) {
  std::vector<std::string> n;
  for (const auto& e : eqs) n.push_back(e.name);
  return n;
}

TEST(RostaTask, SizesAndLayoutFollowTheSeed) {
  using Task = tasc::tasks::rosta::Task;
  static_assert(Task::nq == 9 && Task::nf == 24 && Task::nu == 30 && Task::ny == 11 && Task::nz == 11);
  static_assert(Task::nloops == 4 && Task::nl == 24);
  const TaskModel& m = tasc::find_task("rosta");
  EXPECT_EQ(m.nq(), 9);
  EXPECT_EQ(m.nf(), 24);
  EXPECT_EQ(m.nu(), 30);
  EXPECT_EQ(m.ny(), 11);
  EXPECT_EQ(m.nz(), 11);
  EXPECT_EQ(m.nl(), 24);
  EXPECT_EQ(m.info().loops.size(), 4u);

  const std::vector<std::string> h = {"a.force_z", "a.torque_x", "a.torque_y", "b.u",      "b.v",       "c.u",
                                      "c.v",       "d.range",    "cart.x_r",   "cart.y_r", "cart.psi_r"};
  EXPECT_EQ(names_of(m.info().outputs), h);
  EXPECT_EQ(names_of(m.info().measurements), h);
  EXPECT_EQ(Task::OutputIndex::a_force_z, 0);
  EXPECT_EQ(Task::OutputIndex::b_v, 4);
  EXPECT_EQ(Task::OutputIndex::d_range, 7);
  EXPECT_EQ(Task::OutputIndex::cart_psi_r, 10);

  // Xq: 6 arm joints, then the cart; Xf: a, b, c, d; the seed's feature-d layout x, y, rpy, z.
  EXPECT_STREQ(m.info().robot[0].name, "arm.q1");
  EXPECT_STREQ(m.info().robot[5].name, "arm.q6");
  EXPECT_STREQ(m.info().robot[6].name, "cart.x_r");
  EXPECT_STREQ(m.info().robot[8].name, "cart.psi_r");
  const char* groups[4] = {"a", "b", "c", "d"};
  for (int i = 0; i < 4; ++i) {
    EXPECT_STREQ(m.info().loops[static_cast<size_t>(i)].name, groups[i]);
    EXPECT_STREQ(m.info().feature_groups[static_cast<size_t>(i)].name, groups[i]);
  }
  EXPECT_STREQ(m.info().feature[0].name, "a.yaw");
  EXPECT_STREQ(m.info().feature[5].name, "a.z");
  EXPECT_STREQ(m.info().feature[18].name, "d.x");
  EXPECT_STREQ(m.info().feature[19].name, "d.y");
  EXPECT_STREQ(m.info().feature[23].name, "d.z");
  EXPECT_EQ(m.info().uncertainty_groups.size(), 5u);
}

TEST(TripodLaserTask, Sizes) {
  const TaskModel& m = tasc::find_task("tripod_laser");
  EXPECT_EQ(m.nq(), 6);
  EXPECT_EQ(m.nf(), 12);
  EXPECT_EQ(m.nu(), 18);
  EXPECT_EQ(m.info().loops.size(), 2u);
  const std::vector<std::string> h = {"a.force_z", "a.torque_x", "a.torque_y", "d.range"};
  EXPECT_EQ(names_of(m.info().outputs), h);
  EXPECT_FALSE(m.info().drive.present);
}

}  // namespace

// The measurements a robot coordinate gives directly (RoSta's cart pose, eq. (14)) are marked
// for the loop, which reads them from chi_q; every sensor's measurement is -1.
TEST(TaskStructure, MeasurementsThatAreRobotCoordinatesAreMarked) {
  using R = tasc::tasks::rosta::Task;
  const auto& info = R::info();
  for (int j = 0; j < R::nz; ++j) {
    const std::string name = info.measurements[static_cast<size_t>(j)].name;
    const int q = R::measurement_robot_coordinate[static_cast<size_t>(j)];
    if (name.rfind("cart.", 0) == 0) {
      ASSERT_GE(q, 0) << name;
      EXPECT_EQ(name, info.robot[static_cast<size_t>(q)].name);
    } else {
      EXPECT_EQ(q, -1) << name;
    }
  }
  using T = tasc::tasks::tripod_laser::Task;
  for (int j = 0; j < T::nz; ++j) EXPECT_EQ(T::measurement_robot_coordinate[static_cast<size_t>(j)], -1);
}
