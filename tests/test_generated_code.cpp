// The shape of the code tasc-taskc generates (docs/task-format.md, "The generated code"):
// the RoSta task from this generator equals the one from the generator before the fast
// generator (bench/baseline, a frozen copy of its output), loop_jacobians_qf is
// loop_jacobians without L_u, constants are exact compile-time numbers, the sub-chains all
// loops share are evaluated once per call, and the loops are split into translation units.
#include <gtest/gtest.h>
#include <bare/bare.hpp>
#include <codegen.hpp>
#include <edge_cases/edge_cases.hpp>
#include <minimal/minimal.hpp>
#include <rosta/rosta.hpp>
#include <task_spec.hpp>
#include <tripod_laser/tripod_laser.hpp>

#include <cmath>
#include <random>
#include <regex>
#include <string>

#include "baseline/rosta_baseline.hpp"

namespace {

using Rosta = tasc::tasks::rosta::Task;
using Baseline = tasc::bench::rosta_baseline::Task;

template <class A, class B>
double rel_diff(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return ((a - b).array().abs() / b.array().abs().max(1.0)).maxCoeff();
}

/// A configuration near the nominal one: q +-0.05, u +-0.01, chi_f from features_direct
/// moved by +-0.02 (as in the Jacobian tests).
template <class Task>
struct Point {
  typename Task::VectorP P;
  typename Task::VectorQ q;
  typename Task::VectorF f;
  typename Task::VectorU u;
};
template <class Task>
Point<Task> random_point(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const tasc::TaskInfo& info = Task::info();
  Point<Task> x;
  x.P = Task::default_parameters();
  for (int i = 0; i < Task::nq; ++i) x.q[i] = info.robot[i].nominal + 0.05 * unit(rng);
  for (int i = 0; i < Task::nu; ++i) x.u[i] = info.uncertainty[i].nominal + 0.01 * unit(rng);
  for (int i = 0; i < Task::nf; ++i) x.f[i] = info.feature[i].nominal;
  Task::features_direct(x.P, x.q, x.u, x.f);
  for (int i = 0; i < Task::nf; ++i) x.f[i] += 0.02 * unit(rng);
  return x;
}

TEST(GeneratedCode, RostaEqualsTheBaselineGeneratorsOutput) {
  // bench/baseline/rosta_baseline.* is the old generator's output for tasks/rosta/rosta.yaml.
  // If the task's geometry is changed on purpose, regenerate it (bench/baseline/README.md).
  std::mt19937_64 rng(14);
  double worst = 0;
  for (int n = 0; n < 200; ++n) {
    const auto x = random_point<Rosta>(rng);
    Rosta::VectorL l, lb;
    Rosta::loop_constraints(x.P, x.q, x.f, x.u, l);
    Baseline::loop_constraints(x.P, x.q, x.f, x.u, lb);
    worst = std::max(worst, rel_diff(l, lb));
    Rosta::LoopJacobians J, Jb;
    Rosta::loop_jacobians(x.P, x.q, x.f, x.u, l, J);
    Baseline::loop_jacobians(x.P, x.q, x.f, x.u, lb, Jb);
    worst = std::max({worst, rel_diff(l, lb), rel_diff(J.Lq, Jb.Lq), rel_diff(J.Lu, Jb.Lu)});
    for (int i = 0; i < Rosta::nloops; ++i) worst = std::max(worst, rel_diff(J.Lf[i], Jb.Lf[i]));
    Rosta::FeatureBlocks Lf, Lfb;
    Rosta::feature_jacobians(x.P, x.q, x.f, x.u, l, Lf);
    Baseline::feature_jacobians(x.P, x.q, x.f, x.u, lb, Lfb);
    for (int i = 0; i < Rosta::nloops; ++i) worst = std::max(worst, rel_diff(Lf[i], Lfb[i]));
    Rosta::VectorF f = x.f, fb = x.f;
    ASSERT_EQ(Rosta::features_direct(x.P, x.q, x.u, f), Baseline::features_direct(x.P, x.q, x.u, fb));
    worst = std::max(worst, rel_diff(f, fb));
    Rosta::OutputJacobians F, Fb;
    Rosta::VectorY y, yb;
    Rosta::output_jacobians(x.P, x.q, x.f, y, F);
    Baseline::output_jacobians(x.P, x.q, x.f, yb, Fb);
    worst = std::max({worst, rel_diff(y, yb), rel_diff(F.dq, Fb.dq), rel_diff(F.df, Fb.df)});
  }
  EXPECT_LT(worst, 1e-12) << "the new generator's RoSta differs from the baseline's";
  EXPECT_GT(worst, 0.0) << "rounding differs somewhere (else the comparison compared nothing new)";
}

/// loop_jacobians_qf writes l, L_q and L_f exactly as loop_jacobians, and not L_u.
template <class Task>
void expect_qf_is_loop_jacobians_without_lu() {
  std::mt19937_64 rng(7);
  for (int n = 0; n < 20; ++n) {
    const auto x = random_point<Task>(rng);
    typename Task::VectorL l, lq;
    typename Task::LoopJacobians J, Jq;
    Task::loop_jacobians(x.P, x.q, x.f, x.u, l, J);
    Jq.Lu.setConstant(42.0);
    Task::loop_jacobians_qf(x.P, x.q, x.f, x.u, lq, Jq);
    EXPECT_EQ(lq, l) << Task::name;
    EXPECT_EQ(Jq.Lq, J.Lq) << Task::name;
    for (int i = 0; i < Task::nloops; ++i) EXPECT_EQ(Jq.Lf[i], J.Lf[i]) << Task::name;
    EXPECT_TRUE((Jq.Lu.array() == 42.0).all()) << Task::name << ": loop_jacobians_qf wrote L_u";
    if constexpr (Task::nu > 0) {
      EXPECT_GT(J.Lu.cwiseAbs().maxCoeff(), 0.0) << Task::name;
    }
  }
}

TEST(GeneratedCode, LoopJacobiansQfIsLoopJacobiansWithoutLu) {
  expect_qf_is_loop_jacobians_without_lu<Rosta>();
  expect_qf_is_loop_jacobians_without_lu<tasc::tasks::tripod_laser::Task>();
  expect_qf_is_loop_jacobians_without_lu<tasc::tasks::minimal::Task>();
  expect_qf_is_loop_jacobians_without_lu<tasc::tasks::bare::Task>();
  expect_qf_is_loop_jacobians_without_lu<tasc::tasks::edge_cases::Task>();
}

const std::string kRostaFile = std::string(TASC_SOURCE_DIR) + "/tasks/rosta/rosta.yaml";

TEST(GeneratedSource, ConstantRotationsOfQuarterTurnsAreExact) {
  // rot_x(pi), rot_x(-pi/2) (the Puma's DH alpha), ...: entries exactly 0 or +-1, so no
  // 6.12e-17 for cos(pi/2) anywhere in the folded constants.
  const auto spec = tasc::taskc::load_task(kRostaFile);
  int constants = 0;
  for (const auto& loop : spec.loops)
    for (const auto& e : loop.chain) {
      if (e.kind != tasc::taskc::Elementary::Kind::Constant) continue;
      ++constants;
      for (int i = 0; i < 9; ++i) {
        const double x = e.constant.R(i / 3, i % 3);
        EXPECT_TRUE(x == 0 || std::abs(x) == 1) << loop.name << ": " << e.origin << " R entry " << x;
      }
      for (int i = 0; i < 3; ++i)
        EXPECT_TRUE(e.constant.p(i) == 0 || std::abs(e.constant.p(i)) > 1e-9)
            << loop.name << ": " << e.origin;
    }
  EXPECT_GT(constants, 10);
}

TEST(GeneratedSource, ConstantsAreLiteralsAndSharedSubChainsAreEvaluatedOnce) {
  const auto code = tasc::taskc::generate(tasc::taskc::load_task(kRostaFile));
  // No namespace-scope pose initialised at run time, no near-zero literal.
  EXPECT_EQ(code.source.find("make_pose("), std::string::npos);
  EXPECT_EQ(code.source.find("const tasc::Pose<double> k"), std::string::npos);
  EXPECT_FALSE(std::regex_search(code.source, std::regex(R"([0-9]e-1[5-9])")))
      << "a rounding residue literal";
  // Each arm joint angle's sine and cosine in the values and Jacobians: once for the values,
  // once for the Jacobians (shared_values, shared_jacobians), in no loop (before: 3 functions
  // x 4 loops). (features_direct walks each loop's true chain on its own.)
  for (int j = 0; j < 6; ++j) {
    const std::string call = "std::cos(q[" + std::to_string(j) + "])";
    size_t count = 0;
    for (const auto& [name, text] : code.files) {
      if (name == "rosta_direct.cpp") continue;
      for (size_t at = text.find(call); at != std::string::npos; at = text.find(call, at + 1)) ++count;
    }
    EXPECT_EQ(count, 2u) << call;
  }
  // The files: the public header, the internal one, the shared sub-chains, features_direct,
  // the entry points, four loop parts with one loop each, the equations, the metadata.
  // The loops and the shared sub-chains include no Eigen (they compile fast).
  std::vector<std::string> names;
  for (const auto& [name, text] : code.files) names.push_back(name);
  const std::vector<std::string> expected = {"rosta.hpp",
                                             "rosta_internal.hpp",
                                             "rosta_shared.cpp",
                                             "rosta_direct.cpp",
                                             "rosta_kinematics.cpp",
                                             "rosta_loops_0.cpp",
                                             "rosta_loops_1.cpp",
                                             "rosta_loops_2.cpp",
                                             "rosta_loops_3.cpp",
                                             "rosta_equations.cpp",
                                             "rosta.cpp"};
  EXPECT_EQ(names, expected);
  for (const auto& [name, text] : code.files) {
    if (name == "rosta_shared.cpp" || name == "rosta_direct.cpp" || name.rfind("rosta_loops_", 0) == 0) {
      EXPECT_EQ(text.find("Eigen"), std::string::npos) << name << " includes no Eigen";
      EXPECT_EQ(text.find("#include \"rosta.hpp\""), std::string::npos) << name;
    }
    if (name.rfind("rosta_loops_", 0) != 0) continue;
    const char loop = "abcd"[name[12] - '0'];
    EXPECT_NE(text.find(std::string("void loop_") + loop + "_jacobian("), std::string::npos) << name;
    EXPECT_EQ(text.find("std::cos(q["), std::string::npos) << name << " walks a shared joint";
  }
  // The contract the kernel detects: the exact declaration.
  EXPECT_NE(code.header.find(
                "  /// l, L_q and the L_f blocks of loop_jacobians(); J.Lu is not written.\n"
                "  static void loop_jacobians_qf(const VectorP& P, const VectorQ& q, const VectorF& f, "
                "const VectorU& u,\n"
                "                                VectorL& l, LoopJacobians& J);\n"),
            std::string::npos);
}

TEST(GeneratedSource, ANominalValueChangesOnlyTheMetadataFile) {
  // What keeps a one-line task edit cheap to rebuild: tasc-taskc rewrites only files whose
  // text changed, and a nominal value lives in <name>.cpp alone.
  auto spec = tasc::taskc::load_task(kRostaFile);
  const auto before = tasc::taskc::generate(spec);
  spec.coords[0][0].nominal += 0.125;
  const auto after = tasc::taskc::generate(spec);
  ASSERT_EQ(before.files.size(), after.files.size());
  for (size_t i = 0; i < before.files.size(); ++i)
    EXPECT_EQ(before.files[i].second == after.files[i].second, before.files[i].first != "rosta.cpp")
        << before.files[i].first;
}

}  // namespace
