// The task compiler's diagnostics: every bad task file in tests/task_files/bad must fail
// with a TaskError that names the file, the line to fix and the problem; the good ones in
// tests/task_files/good load and generate code (and, compiled by this build through
// tasc_add_task, behave like the shipped tasks).
#include <gtest/gtest.h>
#include <bare/bare.hpp>
#include <minimal/minimal.hpp>
#include <tasc/jacobian_check.hpp>
#include <tasc/task_model.hpp>

#include <codegen.hpp>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <task_spec.hpp>
#include <vector>

#include "support/task_test_util.hpp"

namespace {

namespace fs = std::filesystem;
using tasc::taskc::TaskError;

const std::string kTaskFiles = TASC_TEST_TASK_FILES;

struct BadFile {
  const char* file;
  int line;
  const char* message;  // substring of the error
};

std::ostream& operator<<(std::ostream& os, const BadFile& b) {
  return os << b.file;
}

const BadFile kBadFiles[] = {
    {"unknown_coordinate.yaml", 15, "unknown coordinate or parameter 'contact.w'"},
    {"rpy_group_size.yaml", 11, "'rpy' needs a group of 6 coordinates; 'tool' has 5"},
    {"trans_two_entries.yaml", 11, "'trans' needs 3 entries (x, y, z), got 2"},
    {"open_loop.yaml", 13,
     "loop 'contact' does not close back to its start: it starts at 'world' and ends at 'tool'"},
    {"bad_expression.yaml", 18, "expression 'kz * * a.z' does not parse: unexpected '*' at column 6"},
    {"duplicate_name.yaml", 12, "duplicate name 'plate' (joint); first declared at"},
    {"unknown_template.yaml", 12, "unknown template 'spring_contct'"},
    {"missing_argument.yaml", 12, "template 'spring_contact' needs the argument 'tool'"},
    {"output_uses_uncertainty.yaml", 18,
     "output 'gap' depends on the uncertainty coordinate 'plate_error.z'"},
    {"unused_feature_group.yaml", 8, "feature group 'spare' appears in no loop"},
    {"unknown_field.yaml", 11, "unknown field 'handels' in object 'plate'"},
    {"yaml_syntax.yaml", 13, "YAML syntax"},
    {"unknown_template_argument.yaml", 16, "template 'spring_contact' has no argument 'tol'"},
    {"template_argument_not_constant.yaml", 18, "'stiff' is not a constant parameter"},
    {"unknown_frame.yaml", 16, "loop 'contact' names 'plat', which is no frame"},
    {"loop_without_joint.yaml", 12, "loop 'contact' contains no joint"},
    {"partial_feature_group.yaml", 16, "uses 5 of the 6 coordinates of feature group 'contact'"},
    {"unknown_transform.yaml", 11, "unknown transform element 'rot_w'"},
    {"missing_include.yaml", 5, "no_such_template.yaml' not found"},
    {"division_by_zero.yaml", 5, "the value of parameter 'stiffness' is not a finite number"},
    {"unknown_function.yaml", 16, "unknown function 'sinh'"},
    {"rotation_divides_by_zero.yaml", 9, "'rot_x': '1/0' divides by zero"},
    {"expression_not_finite.yaml", 9, "'tool.x * 1e999' has a constant part that is not finite"},
    {"nominal_not_a_coordinate.yaml", 16, "'nominal' names 'tool.w', which is not a coordinate"},
};

class BadTaskFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadTaskFile, FailsWithFileLineAndMessage) {
  const BadFile& bad = GetParam();
  const std::string path = kTaskFiles + "/bad/" + bad.file;
  ASSERT_TRUE(fs::exists(path)) << path;
  try {
    tasc::taskc::load_task(path);
    FAIL() << bad.file << " loaded without an error";
  } catch (const TaskError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(bad.message), std::string::npos) << "message: " << what;
    const std::string located = std::string(bad.file) + ":" + std::to_string(bad.line) + ":";
    EXPECT_NE(what.find(located), std::string::npos) << "expected '" << located << "' in: " << what;
    EXPECT_NE(what.find(": error: "), std::string::npos) << what;
    EXPECT_EQ(e.where().line, bad.line) << what;
    EXPECT_GT(e.where().column, 0) << what;
    EXPECT_EQ(fs::path(e.where().file).filename(), bad.file) << what;
    EXPECT_NE(e.message().find(bad.message), std::string::npos) << e.message();
    EXPECT_EQ(what.rfind(e.where().str() + ": error: ", 0), 0u)
        << "what() starts with file:line:col: " << what;
  } catch (const std::exception& e) {
    FAIL() << bad.file << " threw something other than TaskError: " << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(TaskErrors, BadTaskFile, ::testing::ValuesIn(kBadFiles),
                         [](const ::testing::TestParamInfo<BadFile>& info) {
                           std::string n = fs::path(info.param.file).stem().string();
                           return n;
                         });

TEST(TaskErrors, EveryBadFileIsChecked) {
  std::set<std::string> listed, present;
  for (const BadFile& b : kBadFiles) listed.insert(b.file);
  for (const auto& entry : fs::directory_iterator(kTaskFiles + "/bad"))
    if (entry.path().extension() == ".yaml") present.insert(entry.path().filename().string());
  EXPECT_EQ(listed, present);
  EXPECT_GE(present.size(), 8u);
}

TEST(TaskErrors, MissingFileIsATaskError) {
  const std::string path = kTaskFiles + "/bad/does_not_exist.yaml";
  try {
    tasc::taskc::load_task(path);
    FAIL() << "loaded a file that does not exist";
  } catch (const TaskError& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml: error: cannot open task file"),
              std::string::npos)
        << e.what();
  }
}

TEST(TaskErrors, DocumentParserReportsDuplicateKeysWithTheirLine) {
  try {
    tasc::taskc::parse_document("task: a\nloops: {}\ntask: b\n", "inline.yaml");
    FAIL() << "duplicate key accepted";
  } catch (const TaskError& e) {
    EXPECT_EQ(e.where().line, 3);
    EXPECT_NE(
        std::string(e.what()).find("inline.yaml:3:1: error: duplicate key 'task' (first at inline.yaml:1:1)"),
        std::string::npos)
        << e.what();
  }
}

TEST(TaskErrors, ExpressionErrorsPointIntoTheScalar) {
  const tasc::taskc::SourceLocation at{"expr.yaml", 4, 10, {}};
  auto resolve = [](const std::string& name,
                    const tasc::taskc::SourceLocation& where) -> tasc::taskc::ExprPtr {
    if (name == "a.z") return tasc::taskc::var({tasc::taskc::VarKind::Feature, 0});
    throw TaskError(where, "unknown coordinate or parameter '" + name + "'");
  };
  EXPECT_NO_THROW(tasc::taskc::parse_expression("2 * a.z", at, resolve));
  try {
    tasc::taskc::parse_expression("2 * a.q", at, resolve);
    FAIL();
  } catch (const TaskError& e) {
    EXPECT_EQ(e.where().line, 4);
    EXPECT_EQ(e.where().column, 14) << "column of 'a.q' inside the scalar";
  }
  const char* bad[] = {"", "(a.z", "a.z)", "a.z +", "atan2(a.z)", "sin(a.z, a.z)", "a. + 1", "3 $ 4"};
  for (const char* text : bad)
    EXPECT_THROW(tasc::taskc::parse_expression(text, at, resolve), TaskError) << text;
}

TEST(TaskErrors, ScalarColumnsCountFromTheFirstCharacterQuotedOrNot) {
  // Column of the scalar's first character, whether plain, double- or single-quoted, so
  // that a column inside an expression lands on the offending character.
  const auto doc =
      tasc::taskc::parse_document("plain: a + b\ndouble: \"a + b\"\nsingle: 'a + b'\n", "cols.yaml");
  EXPECT_EQ(doc->get("plain")->where.column, 8);
  EXPECT_EQ(doc->get("double")->where.column, 10);
  EXPECT_EQ(doc->get("single")->where.column, 10);
  // bad_expression.yaml line 18 is `    expr: "kz * * a.z"`: the second '*' is column 17.
  try {
    tasc::taskc::load_task(kTaskFiles + "/bad/bad_expression.yaml");
    FAIL() << "bad_expression.yaml loaded";
  } catch (const TaskError& e) {
    EXPECT_EQ(e.where().line, 18) << e.what();
    EXPECT_EQ(e.where().column, 17) << e.what();
  }
}

// ----- good files --------------------------------------------------------------------------

TEST(GoodTaskFile, MinimalLoadsAndGenerates) {
  const tasc::taskc::TaskSpec spec = tasc::taskc::load_task(kTaskFiles + "/good/minimal.yaml");
  using tasc::taskc::VarKind;
  EXPECT_EQ(spec.name, "minimal");
  EXPECT_EQ(spec.size(VarKind::Robot), 6);
  EXPECT_EQ(spec.size(VarKind::Feature), 6);
  EXPECT_EQ(spec.size(VarKind::Uncertainty), 6);
  EXPECT_EQ(spec.loops.size(), 1u);
  EXPECT_EQ(spec.outputs.size(), 2u);
  EXPECT_EQ(spec.measurements.size(), 1u);
  EXPECT_EQ(spec.tunable_count, 1);
  EXPECT_EQ(spec.dependencies.size(), 1u);
  const tasc::taskc::GeneratedCode code = tasc::taskc::generate(spec);
  EXPECT_NE(code.header.find("namespace tasc::tasks::minimal {"), std::string::npos);
  EXPECT_NE(code.header.find("struct Task : tasc::TaskDimensions<6, 6, 6, 2, 1, 1, 1>"), std::string::npos)
      << code.header;
  EXPECT_NE(code.source.find("bool loop_contact_direct("), std::string::npos) << "direct resolution expected";
  EXPECT_NE(code.source.find("void Task::loop_jacobians("), std::string::npos);
}

TEST(GoodTaskFile, BareLoadsAndGeneratesValidEmptySections) {
  const tasc::taskc::TaskSpec spec = tasc::taskc::load_task(kTaskFiles + "/good/bare.yaml");
  EXPECT_EQ(spec.size(tasc::taskc::VarKind::Uncertainty), 0);
  EXPECT_EQ(spec.tunable_count, 0);
  EXPECT_TRUE(spec.measurements.empty());
  const tasc::taskc::GeneratedCode code = tasc::taskc::generate(spec);
  EXPECT_NE(code.header.find("struct Task : tasc::TaskDimensions<6, 6, 0, 1, 0, 0, 1>"), std::string::npos);
  // ISO C++ has no empty unnamed enum (-Wpedantic); an empty index struct is just empty.
  EXPECT_EQ(code.header.find("enum : int {}"), std::string::npos) << code.header;
  EXPECT_NE(code.header.find("struct UncertaintyIndex {};"), std::string::npos) << code.header;
}

TEST(GoodTaskFile, ShippedTasksLoad) {
  for (const char* path :
       {TASC_SOURCE_DIR "/tasks/rosta/rosta.yaml", TASC_SOURCE_DIR "/tasks/tripod_laser/tripod_laser.yaml"}) {
    SCOPED_TRACE(path);
    const tasc::taskc::TaskSpec spec = tasc::taskc::load_task(path);
    EXPECT_FALSE(spec.loops.empty());
    EXPECT_GT(spec.dependencies.size(), 1u) << "the templates are dependencies of the build";
  }
}

/// The good files, compiled by this build (tests/CMakeLists.txt: tasc_add_task), are
/// correct tasks: exact Jacobians, closed loops from features_direct.
template <class Task>
void expect_compiled_task_works() {
  SCOPED_TRACE(Task::name);
  const tasc::CompiledTaskModel<Task> model;
  tasc::JacobianCheckSettings s;
  s.points = 300;
  const tasc::JacobianCheckReport r = tasc::check_jacobians(model, s);
  for (const auto& b : r.blocks) EXPECT_LE(b.max_rel_error, 1e-6) << b.block;

  std::mt19937_64 rng(41);
  const typename Task::VectorP P = Task::default_parameters();
  for (int i = 0; i < 200; ++i) {
    const typename Task::VectorQ q = tasc::test::perturbed(tasc::test::nominal_q<Task>(), 0.2, rng);
    const typename Task::VectorU u = tasc::test::perturbed(tasc::test::nominal_u<Task>(), 0.01, rng);
    typename Task::VectorF f = tasc::test::nominal_f<Task>();
    ASSERT_TRUE(Task::features_direct(P, q, u, f));
    typename Task::VectorL l;
    Task::loop_constraints(P, q, f, u, l);
    ASSERT_LE(tasc::test::max_abs(l), 1e-12);
  }
}

TEST(GoodTaskFile, CompiledMinimalTaskIsCorrect) {
  using Task = tasc::tasks::minimal::Task;
  expect_compiled_task_works<Task>();
  // At the nominal configuration the tool rests on the plate: no contact deformation.
  Task::VectorF f = Task::VectorF::Zero();
  ASSERT_TRUE(Task::features_direct(Task::default_parameters(), tasc::test::nominal_q<Task>(),
                                    Task::VectorU::Zero(), f));
  EXPECT_LT(tasc::test::max_abs(f), 1e-15);
  // 1 mm above the plate: force k * z with the default k = 100.
  Task::VectorQ q = tasc::test::nominal_q<Task>();
  q[Task::RobotIndex::tool_z] += 0.001;
  ASSERT_TRUE(Task::features_direct(Task::default_parameters(), q, Task::VectorU::Zero(), f));
  Task::VectorY y;
  Task::outputs(Task::default_parameters(), q, f, y);
  EXPECT_NEAR(y[Task::OutputIndex::force], 0.1, 1e-12);
}

TEST(GoodTaskFile, CompiledBareTaskIsCorrect) {
  expect_compiled_task_works<tasc::tasks::bare::Task>();
}

}  // namespace
