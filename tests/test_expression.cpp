// The task compiler's scalar expressions (tasks/compiler/expression.hpp): parsing,
// precedence, constant folding, and symbolic derivatives against central differences of
// an independent evaluator (the derivatives end up in every generated F_q, F_f, H_q, H_f).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <expression.hpp>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

namespace {

using tasc::taskc::Expr;
using tasc::taskc::ExprPtr;
using tasc::taskc::SourceLocation;
using tasc::taskc::Var;
using tasc::taskc::VarKind;

const Var kX{VarKind::Feature, 0}, kY{VarKind::Feature, 1}, kK{VarKind::Tunable, 0};

ExprPtr parse(const std::string& text) {
  return tasc::taskc::parse_expression(text, SourceLocation{"test", 1, 1, {}},
                                       [](const std::string& name, const SourceLocation& at) -> ExprPtr {
                                         if (name == "x") return tasc::taskc::var(kX);
                                         if (name == "y") return tasc::taskc::var(kY);
                                         if (name == "k") return tasc::taskc::var(kK);
                                         if (name == "two") return tasc::taskc::num(2);
                                         throw tasc::taskc::TaskError(at, "unknown '" + name + "'");
                                       });
}

/// Independent evaluator of the expression tree.
double eval(const ExprPtr& e, double x, double y, double k) {
  using Op = Expr::Op;
  auto a = [&](size_t i) { return eval(e->args[i], x, y, k); };
  switch (e->op) {
    case Op::Num: return e->value;
    case Op::Var: return e->var == kX ? x : e->var == kY ? y : k;
    case Op::Neg: return -a(0);
    case Op::Add: return a(0) + a(1);
    case Op::Sub: return a(0) - a(1);
    case Op::Mul: return a(0) * a(1);
    case Op::Div: return a(0) / a(1);
    case Op::Pow: return std::pow(a(0), a(1));
    case Op::Call:
      if (e->fn == "sin") return std::sin(a(0));
      if (e->fn == "cos") return std::cos(a(0));
      if (e->fn == "tan") return std::tan(a(0));
      if (e->fn == "asin") return std::asin(a(0));
      if (e->fn == "acos") return std::acos(a(0));
      if (e->fn == "atan") return std::atan(a(0));
      if (e->fn == "sqrt") return std::sqrt(a(0));
      if (e->fn == "exp") return std::exp(a(0));
      if (e->fn == "log") return std::log(a(0));
      if (e->fn == "atan2") return std::atan2(a(0), a(1));
      break;
  }
  throw std::logic_error("eval: unknown expression");
}

// Defined for x, y in [0.2, 0.9] and k in [1, 2].
const char* kExpressions[] = {
    "x + y",
    "x - y - 1",
    "x - (y - 1)",
    "x / (y * 2)",
    "x / y / 2",
    "-x^2",
    "(-x)^2 + 3*y^3",
    "x^y",
    "2^-x",
    "x^2^y",
    "k * x / y",
    "sin(x) * cos(y)",
    "tan(x / 3)",
    "asin(x / 3) + acos(y / 3)",
    "atan(x * y)",
    "sqrt(x * x + y * y)",
    "exp(-x) * log(y * y + 1)",
    "atan2(y, x)",
    "atan2(x * y, 1 + x)",
    "atan2(2, x)",
    "-(x - y) * -(y + 1)",
    "two * pi * x - pi / 2",
    "1 / (1 + exp(-k * (x - y)))",
};

TEST(Expression, SymbolicDerivativesMatchCentralDifferences) {
  std::mt19937_64 rng(51);
  std::uniform_real_distribution<double> pos(0.2, 0.9), kd(1, 2);
  for (const char* text : kExpressions) {
    SCOPED_TRACE(text);
    const ExprPtr e = parse(text);
    const ExprPtr dx = tasc::taskc::derivative(e, kX), dy = tasc::taskc::derivative(e, kY);
    const ExprPtr dk = tasc::taskc::derivative(e, kK);
    const ExprPtr dother = tasc::taskc::derivative(e, Var{VarKind::Robot, 0});
    EXPECT_TRUE(dother->is_num(0)) << "derivative by an absent variable is exactly 0";
    for (int i = 0; i < 50; ++i) {
      const double x = pos(rng), y = pos(rng), k = kd(rng), h = 1e-6;
      const double nx = (eval(e, x + h, y, k) - eval(e, x - h, y, k)) / (2 * h);
      const double ny = (eval(e, x, y + h, k) - eval(e, x, y - h, k)) / (2 * h);
      const double nk = (eval(e, x, y, k + h) - eval(e, x, y, k - h)) / (2 * h);
      ASSERT_NEAR(eval(dx, x, y, k), nx, 1e-7 * std::max(1.0, std::abs(nx))) << "d/dx at " << x << ", " << y;
      ASSERT_NEAR(eval(dy, x, y, k), ny, 1e-7 * std::max(1.0, std::abs(ny))) << "d/dy at " << x << ", " << y;
      ASSERT_NEAR(eval(dk, x, y, k), nk, 1e-7 * std::max(1.0, std::abs(nk))) << "d/dk at " << x << ", " << y;
    }
  }
}

TEST(Expression, PrecedenceAndAssociativity) {
  const double x = 0.3, y = 0.7, k = 1.5;
  EXPECT_DOUBLE_EQ(eval(parse("x - y - 1"), x, y, k), (x - y) - 1);
  EXPECT_DOUBLE_EQ(eval(parse("x / y / 2"), x, y, k), (x / y) / 2);
  EXPECT_DOUBLE_EQ(eval(parse("x + y * 2"), x, y, k), x + y * 2);
  EXPECT_DOUBLE_EQ(eval(parse("-x^2"), x, y, k), -(x * x));
  EXPECT_DOUBLE_EQ(eval(parse("x^2^y"), x, y, k), std::pow(x, std::pow(2, y))) << "^ is right associative";
  EXPECT_DOUBLE_EQ(eval(parse("2^-x"), x, y, k), std::pow(2, -x));
  EXPECT_DOUBLE_EQ(eval(parse("-x * y"), x, y, k), -x * y);
  EXPECT_DOUBLE_EQ(eval(parse("x * -y"), x, y, k), x * -y);
  EXPECT_DOUBLE_EQ(eval(parse("1e-3 * x"), x, y, k), 1e-3 * x);
  EXPECT_DOUBLE_EQ(eval(parse(".5 * x"), x, y, k), 0.5 * x);
}

TEST(Expression, ConstantsFold) {
  EXPECT_TRUE(parse("pi / 2")->is_num(M_PI / 2));
  EXPECT_TRUE(parse("2 * (3 - 1)^2")->is_num(8));
  EXPECT_TRUE(parse("atan2(1, 1)")->is_num(std::atan2(1, 1)));
  EXPECT_TRUE(parse("sqrt(two * 8)")->is_num(4));
  EXPECT_TRUE(parse("0 * x")->is_num(0));
  EXPECT_EQ(parse("1 * x")->op, Expr::Op::Var);
  EXPECT_EQ(parse("x + 0")->op, Expr::Op::Var);
  EXPECT_EQ(parse("--x")->op, Expr::Op::Var);
  EXPECT_DOUBLE_EQ(tasc::taskc::constant_value(parse("-0.25 * 4")), -1.0);
  EXPECT_THROW(tasc::taskc::constant_value(parse("x")), std::logic_error);
  EXPECT_FALSE(parse("1 / 0")->is_num()) << "division by zero is not folded";
}

TEST(Expression, VariablesAndDependence) {
  std::set<Var> vars;
  tasc::taskc::collect_vars(parse("k * x / (x + y)"), vars);
  EXPECT_EQ(vars, (std::set<Var>{kX, kY, kK}));
  EXPECT_TRUE(tasc::taskc::depends_on_coordinates(parse("k * x")));
  EXPECT_FALSE(tasc::taskc::depends_on_coordinates(parse("k * 2"))) << "a tunable parameter is no coordinate";
}

TEST(Expression, CppRenderingUsesArraysAndExactLiterals) {
  auto name = [](Var v) {
    static const char* arrays[4] = {"q", "f", "u", "P"};
    return std::string(arrays[static_cast<int>(v.kind)]) + "[" + std::to_string(v.index) + "]";
  };
  EXPECT_EQ(tasc::taskc::to_cpp(parse("k * x / y"), name), "P[0] * f[0] / f[1]");
  EXPECT_EQ(tasc::taskc::to_cpp(parse("x^2"), name), "(f[0] * f[0])");
  EXPECT_EQ(tasc::taskc::to_cpp(parse("x^y"), name), "std::pow(f[0], f[1])");
  EXPECT_EQ(tasc::taskc::to_cpp(parse("x / (y * 2)"), name), "f[0] / (f[1] * 2.0)");
  EXPECT_EQ(tasc::taskc::to_cpp(parse("x - (y - 1)"), name), "f[0] - (f[1] - 1.0)");
  EXPECT_EQ(tasc::taskc::to_cpp(parse("x * -0.1"), name), "f[0] * (-0.10000000000000001)");
  EXPECT_EQ(tasc::taskc::to_cpp(parse("atan2(y, x)"), name), "std::atan2(f[1], f[0])");
  EXPECT_EQ(tasc::taskc::to_cpp(parse("pi"), name), "3.1415926535897931");
}

TEST(Expression, TextRenderingParsesBackToTheSameFunction) {
  // to_text writes the comments of generated code. Left-nested powers ((a^b)^c) are left
  // out: to_text prints them without parentheses (see the test report).
  auto name = [](Var v) {
    return v == kX ? std::string("x") : v == kY ? std::string("y") : std::string("k");
  };
  for (const char* text : kExpressions) {
    SCOPED_TRACE(text);
    const ExprPtr e = parse(text);
    const std::string rendered = tasc::taskc::to_text(e, name);
    const ExprPtr back = parse(rendered);
    for (double x : {0.25, 0.5, 0.8})
      EXPECT_NEAR(eval(back, x, 0.6, 1.3), eval(e, x, 0.6, 1.3), 1e-5) << "rendered as " << rendered;
  }
}

int depth(const Expr& e) {
  int d = 0;
  for (const auto& a : e.args) d = std::max(d, depth(*a));
  return d + 1;
}

std::string chain(const std::string& item, const std::string& op, int n) {
  std::string out = item;
  for (int i = 1; i < n; ++i) out += op + item;
  return out;
}

TEST(Expression, LongChainsBecomeBalancedTreesWithTheSameValue) {
  // Up to 16 operands fold left to right as written; longer chains are balanced, so that
  // no recursion over them (derivative, rendering, destruction) is as deep as they are long.
  EXPECT_EQ(depth(*parse(chain("x", " + ", 16))), 16);
  const ExprPtr sum = parse(chain("x", " + ", 100000) + " - y");
  EXPECT_LT(depth(*sum), 40);
  EXPECT_NEAR(eval(sum, 0.5, 0.25, 0), 50000 - 0.25, 1e-9);
  const ExprPtr product = parse(chain("x", " * ", 40) + " / y / y / y");
  EXPECT_LT(depth(*product), 16);
  EXPECT_NEAR(eval(product, 1.01, 2, 0), std::pow(1.01, 40) / 8, 1e-12);
  const ExprPtr d = tasc::taskc::derivative(product, kX);
  EXPECT_NEAR(eval(d, 1.01, 2, 0), 40 * std::pow(1.01, 39) / 8, 1e-10);
  // Signs are counted, not nested.
  EXPECT_EQ(depth(*parse(std::string(100001, '-') + "x")), 2);
  EXPECT_NEAR(eval(parse(std::string(100001, '-') + "x"), 0.5, 0, 0), -0.5, 0);
}

TEST(Expression, NestingDeeperThanTheLimitIsAnErrorAtItsColumn) {
  const int limit = tasc::taskc::limits::kExpressionDepth;
  EXPECT_NO_THROW(parse(std::string(limit, '(') + "x" + std::string(limit, ')')));
  try {
    parse(std::string(limit + 1, '(') + "x" + std::string(limit + 1, ')'));
    FAIL() << "parsed";
  } catch (const tasc::taskc::TaskError& e) {
    EXPECT_EQ(e.where().column, 1 + limit) << e.what();
    EXPECT_NE(std::string(e.what()).find("nested deeper than 256 levels"), std::string::npos);
  }
  EXPECT_THROW(parse(chain("x", "^", limit + 2)), tasc::taskc::TaskError);
}

TEST(Expression, NonFinitePartsAreFoundInTheExpressionAndNotBeyond) {
  EXPECT_EQ(tasc::taskc::non_finite_part(parse("x * 1e308")), nullptr);
  EXPECT_STREQ(tasc::taskc::non_finite_part(parse("x * 1e999")), "has a constant part that is not finite");
  EXPECT_STREQ(tasc::taskc::non_finite_part(parse("x / (1 - 1)")), "divides by zero");
  EXPECT_STREQ(tasc::taskc::non_finite_part(parse("x + 1/0")), "divides by zero");
  EXPECT_STREQ(tasc::taskc::non_finite_part(parse("x + sqrt(-1)")), "has a constant part that is not finite");
  EXPECT_STREQ(tasc::taskc::non_finite_part(tasc::taskc::derivative(parse("x * 1e308 * 1e308"), kX)),
               "has a constant part that is not finite");
}

TEST(Expression, CppStatementsNameEachSharedSubexpressionOnce) {
  auto name = [](Var v) { return std::string(v == kX ? "x" : v == kY ? "y" : "k"); };
  // d/dx of 20 nested sines: each inner sine appears in its cosine and in the next
  // derivative; written once each, as a temporary.
  std::string text = "x";
  for (int i = 0; i < 20; ++i) text = "sin(" + text + ")";
  int next = 0;
  const auto code = tasc::taskc::to_cpp_statements(tasc::taskc::derivative(parse(text), kX), name, next);
  EXPECT_EQ(next, static_cast<int>(code.temporaries.size()));
  EXPECT_GE(code.temporaries.size(), 10u);
  size_t size = code.value.size();
  for (const auto& t : code.temporaries) size += t.size();
  EXPECT_LT(size, 3000u) << "each sine written once, not once per use";
  // Small expressions stay inline, as to_cpp writes them.
  next = 0;
  const auto small = tasc::taskc::to_cpp_statements(parse("k * x / y"), name, next);
  EXPECT_TRUE(small.temporaries.empty());
  EXPECT_EQ(small.value, "k * x / y");
}

}  // namespace
