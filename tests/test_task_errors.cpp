// The task compiler's diagnostics: every bad task file in tests/task_files/bad must fail
// with a TaskError that names the file, the line to fix and the problem; the good ones in
// tests/task_files/good load and generate code (and, compiled by this build through
// tasc_add_task, behave like the shipped tasks).
#include <gtest/gtest.h>
#include <bare/bare.hpp>
#include <edge_cases/edge_cases.hpp>
#include <minimal/minimal.hpp>
#include <tasc/jacobian_check.hpp>
#include <tasc/task_model.hpp>

#include <cmath>
#include <codegen.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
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
    // The compiler survives any file (issue 11, section 2): each limit is a located error.
    {"self_alias.yaml", 1, "an alias refers to a node that contains it (a cycle)"},
    {"alias_bomb.yaml", 4, "more than 100000 YAML nodes with its aliases expanded"},
    {"include_dev_zero.yaml", 3,
     "included file '/dev/zero': cannot read task file: it is not a regular file"},
    {"include_directory.yaml", 3, "bad/.': cannot read task file: it is a directory"},
    {"include_empty_name.yaml", 3, "an include entry names no file"},
    {"include_long_name.yaml", 3, "File name too long"},
    {"derivative_not_finite.yaml", 31,
     "the derivative of 'contact.z*1e308*1e308' by 'contact.z' has a constant part that is not finite"},
    {"divides_by_constant_zero.yaml", 31, "'contact.z / (2 - 2)' divides by zero"},
    {"pose_not_finite.yaml", 19, "is not finite (its translations overflow)"},
    // Ranges of coordinates and parameters (issue 11, section 5).
    {"range_unknown_coordinate.yaml", 33, "'range' names 'tool.w', which is not a coordinate"},
    {"range_empty.yaml", 33, "the range of 'tool.x' is [1, -1]: min must be below max"},
    {"range_not_finite.yaml", 33, "the maximum of 'tool.x' is not a finite number ('1e999')"},
    {"range_excludes_nominal.yaml", 33, "the nominal value 0 of 'tool.z' is outside its range [0.5, 1]"},
    {"range_not_a_pair.yaml", 33, "the range of 'tool.x' needs 2 entries [min, max], got 3"},
    {"parameter_range_empty.yaml", 5, "parameter 'k' has the range [200, 100]: min must be below max"},
    {"parameter_range_not_finite.yaml", 5, "'max' of k is not a finite number ('1e999')"},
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

// ----- inputs too big, too deep, too odd (issue 11, section 2) ----------------------------

/// A scratch directory for generated task files (the big reproducers are not committed).
class Scratch {
 public:
  Scratch() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / (std::string("taskc_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~Scratch() { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

 private:
  fs::path dir_;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// good/minimal.yaml with its outputs replaced by one output `y = expr` on line kExprLine.
std::string minimal_with_output(const std::string& expr) {
  const std::string minimal = read_file(kTaskFiles + "/good/minimal.yaml");
  return minimal.substr(0, minimal.find("outputs:")) + "outputs:\n  - name: y\n    expr: \"" + expr + "\"\n";
}
constexpr int kExprLine = 34;

std::string repeat(const std::string& s, size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (size_t i = 0; i < n; ++i) out += s;
  return out;
}

std::string joined(const std::string& item, const std::string& op, size_t n) {
  std::string out = item;
  for (size_t i = 1; i < n; ++i) out += op + item;
  return out;
}

/// Loads `text` as a task file: the TaskError it must raise (line and message), or "" when
/// it loads.
std::string load_error(const Scratch& scratch, const std::string& text, int* line = nullptr) {
  try {
    tasc::taskc::load_task(scratch.write("task.yaml", text));
    return "";
  } catch (const TaskError& e) {
    if (line) *line = e.where().line;
    EXPECT_GT(e.where().column, 0) << e.what();
    return e.what();
  }
}

TEST(TaskLimits, DeepNestingIsALocatedErrorNotAStackOverflow) {
  const Scratch scratch;
  const std::pair<const char*, std::string> cases[] = {
      {"20000 parentheses", repeat("(", 20000) + "tool.x" + repeat(")", 20000)},
      {"50000 nested sin", repeat("sin(", 50000) + "tool.x" + repeat(")", 50000)},
      {"2000 nested sin", repeat("sin(", 2000) + "tool.x" + repeat(")", 2000)},
      {"2^2^...^2, 60000 terms", joined("2", "^", 60000)},
      {"x^x^...^x, 60000 terms", joined("tool.x", "^", 60000)},
  };
  for (const auto& [what, expr] : cases) {
    SCOPED_TRACE(what);
    int line = 0;
    const std::string error = load_error(scratch, minimal_with_output(expr), &line);
    EXPECT_NE(error.find("task.yaml:" + std::to_string(kExprLine) + ":"), std::string::npos) << error;
    EXPECT_NE(error.find("nested deeper than 256 levels"), std::string::npos) << error;
    EXPECT_LT(error.size(), 400u) << "the message quotes an excerpt, not the whole expression";
  }
}

TEST(TaskLimits, HugeSumsProductsAndSignsLoadAndGenerate) {
  // Parsed iteratively into balanced trees: no recursion as deep as the input is long.
  const Scratch scratch;
  const size_t terms = 1000000 / 7;  // "tool.x+" : a 1 MB sum
  auto spec =
      tasc::taskc::load_task(scratch.write("sum.yaml", minimal_with_output(joined("tool.x", "+", terms))));
  tasc::taskc::GeneratedCode code = tasc::taskc::generate(spec);
  EXPECT_NE(code.source.find("F.dq(0, 0) = " + std::to_string(terms) + ".0;"), std::string::npos);
  // A 1 MB product and 100000 signs load; -...-x with an even count is x.
  EXPECT_EQ(load_error(scratch, minimal_with_output(joined("tool.x", "*", terms))), "");
  spec = tasc::taskc::load_task(
      scratch.write("signs.yaml", minimal_with_output(repeat("-", 100000) + "tool.x")));
  code = tasc::taskc::generate(spec);
  EXPECT_NE(code.source.find("y[0] = q[0];"), std::string::npos);
  // Longer than the expression limit: an error, not a slow load.
  const std::string error =
      load_error(scratch, minimal_with_output(joined("tool.x", "+", (1u << 20) / 7 + 10)));
  EXPECT_NE(error.find("more than the limit of 1048576"), std::string::npos) << error;
}

/// Size of the generated source for `expr` as the only output.
size_t generated_size(const Scratch& scratch, const std::string& expr) {
  const auto spec = tasc::taskc::load_task(scratch.write("size.yaml", minimal_with_output(expr)));
  return tasc::taskc::generate(spec).source.size();
}

TEST(TaskLimits, GeneratedCodeGrowsLinearlyWithTheExpression) {
  // The work of code generation is its output: 10x the expression must give about 10x the
  // code (it gave 100x for nested sin and sine products, whose derivatives repeat their
  // subexpressions; the generator now names each shared one once).
  const Scratch scratch;
  const size_t base = generated_size(scratch, "1");
  auto growth = [&](const std::string& small, const std::string& large) {
    return static_cast<double>(generated_size(scratch, large) - base) /
           static_cast<double>(generated_size(scratch, small) - base);
  };
  EXPECT_LT(growth(repeat("sin(", 25) + "tool.x" + repeat(")", 25),
                   repeat("sin(", 250) + "tool.x" + repeat(")", 250)),
            15);
  EXPECT_LT(growth(joined("sin(tool.x)", "*", 300), joined("sin(tool.x)", "*", 3000)), 15);
  EXPECT_LT(growth(joined("tool.x*tool.y", "+", 2000), joined("tool.x*tool.y", "+", 20000)), 15);
  EXPECT_LT(growth(joined("(tool.x+1)", "/", 300), joined("(tool.x+1)", "/", 3000)), 15);
}

TEST(TaskLimits, FilesThatAreNoTaskFilesAreErrorsNamingThem) {
  const Scratch scratch;
  for (const char* path : {"/dev/zero", ".", "", "/"}) {
    SCOPED_TRACE(path);
    try {
      tasc::taskc::load_task(path);
      FAIL() << "loaded";
    } catch (const TaskError& e) {
      EXPECT_NE(std::string(e.what()).find(": error: cannot "), std::string::npos) << e.what();
    }
  }
  // Bigger than 2 MiB (a comment), as the task file or as an include.
  const std::string big = scratch.write("big.yaml", "# " + repeat("x", (2u << 20) + 1) + "\n");
  try {
    tasc::taskc::load_task(big);
    FAIL() << "loaded";
  } catch (const TaskError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit of 2097152"), std::string::npos) << e.what();
  }
  int line = 0;
  const std::string error = load_error(scratch, "task: t\ninclude:\n  - big.yaml\n", &line);
  EXPECT_EQ(line, 3) << error;
  EXPECT_NE(error.find("more than the limit of 2097152"), std::string::npos) << error;
}

TEST(TaskLimits, CrAndCrLfLineEndsReadLikeLf) {
  const Scratch scratch;
  const std::string minimal = read_file(kTaskFiles + "/good/minimal.yaml");
  const std::string bad = read_file(kTaskFiles + "/bad/unknown_field.yaml");
  for (const char* eol : {"\r", "\r\n"}) {
    SCOPED_TRACE(eol[1] ? "CR LF" : "CR");
    auto convert = [&](std::string text) {
      for (size_t at = 0; (at = text.find('\n', at)) != std::string::npos; at += std::strlen(eol))
        text.replace(at, 1, eol);
      return text;
    };
    const auto spec = tasc::taskc::load_task(scratch.write("minimal.yaml", convert(minimal)));
    EXPECT_EQ(spec.outputs.size(), 2u);
    EXPECT_EQ(spec.loops.size(), 1u);
    int line = 0;
    const std::string error = load_error(scratch, convert(bad), &line);
    EXPECT_EQ(line, 11) << error;
    EXPECT_NE(error.find("unknown field 'handels'"), std::string::npos) << error;
  }
}

TEST(TaskLimits, AliasBombsInTemplatesAndTemplateInstancesAreBounded) {
  const Scratch scratch;
  // A billion laughs inside an included template: an error in the template's file.
  std::string lol = "template: bomb\narguments:\n  a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    lol += "  a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) lol += (k ? ", *a" : "*a") + std::to_string(i - 1);
    lol += "]\n";
  }
  scratch.write("bomb.yaml", lol);
  try {
    tasc::taskc::load_task(scratch.write("task.yaml", "task: t\ninclude: [bomb.yaml]\n"));
    FAIL() << "loaded";
  } catch (const TaskError& e) {
    EXPECT_EQ(fs::path(e.where().file).filename(), "bomb.yaml") << e.what();
    EXPECT_GT(e.where().line, 2) << e.what();
    EXPECT_NE(std::string(e.what()).find("more than 100000 YAML nodes"), std::string::npos) << e.what();
  }
  // Each instance copies its template: 400 instances of a 5000-node template.
  std::string big = "template: big\nobjects:\n  ${as}:\n    parent: world\n    handles:\n";
  for (int i = 0; i < 1000; ++i) big += "      h" + std::to_string(i) + ": {trans: [0, 0, 1]}\n";
  scratch.write("big.yaml", big);
  std::string task = "task: t\ninclude: [big.yaml]\nuse:\n";
  for (int i = 0; i < 400; ++i) task += "  - {template: big, as: i" + std::to_string(i) + "}\n";
  const std::string error = load_error(scratch, task);
  EXPECT_NE(error.find("the template instances make more than 200000 nodes"), std::string::npos) << error;
  // Text splicing: 2000 copies of a 1000-character argument in one scalar.
  scratch.write("splice.yaml", "template: splice\narguments: {a: ~}\nparameters:\n  ${as}.p: \"" +
                                   repeat("${a}", 2000) + "\"\n");
  const std::string spliced =
      load_error(scratch, "task: t\ninclude: [splice.yaml]\nuse:\n  - {template: splice, as: s, with: {a: " +
                              repeat("1", 1000) + "}}\n");
  EXPECT_NE(spliced.find("the text spliced from template arguments exceeds the limit of 1048576 bytes"),
            std::string::npos)
      << spliced;
}

TEST(TaskLimits, YamlNestingDeeperThan64IsAnError) {
  const Scratch scratch;
  int line = 0;
  const std::string error =
      load_error(scratch, "task: t\nnotes: " + repeat("[", 70) + repeat("]", 70) + "\n", &line);
  EXPECT_EQ(line, 2) << error;
  EXPECT_NE(error.find("nested deeper than 64 levels"), std::string::npos) << error;
  EXPECT_EQ(load_error(scratch, "task: t\nnotes: " + repeat("[", 60) + repeat("]", 60) + "\n")
                .find("nested deeper"),
            std::string::npos);
}

// ----- ranges ------------------------------------------------------------------------------

TEST(TaskRanges, TunableParametersAlwaysHaveAFiniteRange) {
  const auto spec = tasc::taskc::load_task(TASC_SOURCE_DIR "/tasks/rosta/rosta.yaml");
  for (const auto& p : spec.parameters) {
    SCOPED_TRACE(p.name);
    EXPECT_TRUE(std::isfinite(p.min) && std::isfinite(p.max)) << p.min << " " << p.max;
    EXPECT_LT(p.min, p.max);
    EXPECT_LE(p.min, p.value);
    EXPECT_GE(p.max, p.value);
    EXPECT_LT(p.max - p.min, 1e8) << "a physical range, not the old +-1e300";
  }
  // The default span of a parameter without min and max: value/10 .. 10 value.
  const Scratch scratch;
  std::string minimal = read_file(kTaskFiles + "/good/minimal.yaml");
  const std::string k = "k: {value: 100, tunable: true, unit: N/m, min: 0}";
  minimal.replace(
      minimal.find(k), k.size(),
      "k: {value: 100, tunable: true}\n  n: {value: -2, tunable: true}\n  o: {value: 0, tunable: true}");
  const auto s2 = tasc::taskc::load_task(scratch.write("span.yaml", minimal));
  auto find = [&](const std::string& n) {
    for (const auto& p : s2.parameters)
      if (p.name == n) return p;
    throw std::runtime_error("no parameter " + n);
  };
  EXPECT_EQ(find("k").min, 10);
  EXPECT_EQ(find("k").max, 1000);
  EXPECT_EQ(find("n").min, -20);
  EXPECT_EQ(find("n").max, -0.2);
  EXPECT_EQ(find("o").min, -1);
  EXPECT_EQ(find("o").max, 1);
}

TEST(TaskRanges, CoordinateRangesComeFromTheTemplatesAndTheTask) {
  const auto spec = tasc::taskc::load_task(TASC_SOURCE_DIR "/tasks/rosta/rosta.yaml");
  auto coord = [&](const std::string& name) {
    for (const auto& c : spec.coords[0])
      if (c.name == name) return c;
    throw std::runtime_error("no coordinate " + name);
  };
  const double deg = M_PI / 180;
  EXPECT_NEAR(coord("arm.q1").min, -160 * deg, 1e-12);  // puma560.yaml: the toolbox's qlim
  EXPECT_NEAR(coord("arm.q2").max, 225 * deg, 1e-12);
  EXPECT_NEAR(coord("arm.q3").min, -225 * deg, 1e-12);
  EXPECT_NEAR(coord("arm.q4").max, 266 * deg, 1e-12);  // rosta.yaml widens the template's q4
  EXPECT_NEAR(coord("arm.q5").max, 100 * deg, 1e-12);
  EXPECT_EQ(coord("cart.x_r").min, -100);  // diff_drive_cart.yaml
  for (const auto& cs : spec.coords)
    for (const auto& c : cs) {
      EXPECT_LT(c.min, c.max) << c.name;
      EXPECT_GE(c.nominal, c.min) << c.name;
      EXPECT_LE(c.nominal, c.max) << c.name;
    }
  // Undeclared: the default span.
  for (const auto& c : spec.coords[2]) {
    EXPECT_EQ(c.min, -tasc::kDefaultCoordinateSpan) << c.name;
    EXPECT_EQ(c.max, tasc::kDefaultCoordinateSpan) << c.name;
  }
  // The generator writes them into TaskInfo (the kernel's plausibility limits).
  const std::string source = tasc::taskc::generate(spec).source;
  const size_t q1 = source.find("{\"arm.q1\", \"arm\", ");
  ASSERT_NE(q1, std::string::npos);
  EXPECT_NE(source.substr(q1, source.find('\n', q1) - q1).find(", -2.79252680319092"), std::string::npos);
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

/// Everything the compiler accepts compiles: edge_cases.yaml (long sums and products, deep
/// nesting, many signs, multi-line text) is compiled by this build; its derivatives, written
/// with temporaries, are exact.
TEST(GoodTaskFile, CompiledEdgeCasesTaskIsCorrect) {
  using Task = tasc::tasks::edge_cases::Task;
  expect_compiled_task_works<Task>();
  EXPECT_EQ(std::string(Task::info().parameters[0].unit), "N \"m\" \\\\");  // single-quoted YAML
  EXPECT_EQ(std::string(Task::info().outputs[8].unit), "a\\nb\t\"c\"");
  EXPECT_EQ(Task::info().robot[2].min, -1);
  EXPECT_EQ(Task::info().robot[2].max, 2);
}

}  // namespace
