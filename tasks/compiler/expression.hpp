// Scalar expressions of coordinates and parameters (the seed's `h := [kz*Xf[6], ...]`):
// parsed from task files, differentiated symbolically, emitted as C++.
#pragma once

#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "document.hpp"

namespace tasc::taskc {

/// What a variable of an expression stands for.
enum class VarKind { Robot = 0, Feature = 1, Uncertainty = 2, Tunable = 3 };

struct Var {
  VarKind kind;
  int index;  // into chi_q, chi_f, chi_u or the tunable-parameter vector
  auto operator<=>(const Var&) const = default;
};

struct Expr;
using ExprPtr = std::shared_ptr<const Expr>;

struct Expr {
  enum class Op { Num, Var, Neg, Add, Sub, Mul, Div, Pow, Call };
  Op op = Op::Num;
  double value = 0;  // Num
  tasc::taskc::Var var{VarKind::Robot, -1};
  std::string fn;  // Call
  std::vector<ExprPtr> args;

  bool is_num() const { return op == Op::Num; }
  bool is_num(double v) const { return op == Op::Num && value == v; }
};

// Smart constructors fold constants and drop neutral elements, so that derivatives of
// ordinary task expressions come out as the short expressions a person would write.
ExprPtr num(double v);
ExprPtr var(Var v);
ExprPtr neg(ExprPtr a);
ExprPtr add(ExprPtr a, ExprPtr b);
ExprPtr sub(ExprPtr a, ExprPtr b);
ExprPtr mul(ExprPtr a, ExprPtr b);
ExprPtr div(ExprPtr a, ExprPtr b);
ExprPtr pow(ExprPtr a, ExprPtr b);
ExprPtr call(const std::string& fn, std::vector<ExprPtr> args);

/// Resolves a name to a number (constants, constant parameters) or a variable.
/// Throws TaskError (at `where`) for unknown names.
using NameResolver = std::function<ExprPtr(const std::string& name, const SourceLocation& where)>;

/// Parses "kz * a.z", "b.x / b.z", "pi/2", "-0.1", "atan2(y, x)". Errors point at the
/// column inside the scalar.
ExprPtr parse_expression(const std::string& text, const SourceLocation& where, const NameResolver& resolve);

ExprPtr derivative(const ExprPtr& e, Var v);
void collect_vars(const ExprPtr& e, std::set<Var>& out);
bool depends_on_coordinates(const ExprPtr& e);
/// Why a constant part of `e` is not a finite number ("divides by zero", "has a constant
/// part that is not finite"), or nullptr when every one is. Linear in the nodes of `e`.
const char* non_finite_part(const ExprPtr& e);
/// Value when the expression has no variables; throws otherwise.
double constant_value(const ExprPtr& e);

/// Emits C++ for `e`; `name(var)` gives the C++ spelling of a variable.
std::string to_cpp(const ExprPtr& e, const std::function<std::string(Var)>& name);
/// C++ for generated code: temporaries `const double e<N> = ...;` for every subexpression
/// used more than once (derivatives share them) and every 12 levels of nesting, then the
/// value; linear in the number of distinct nodes. `next_temporary` numbers the temporaries.
struct CppStatements {
  std::vector<std::string> temporaries;
  std::string value;
};
CppStatements to_cpp_statements(const ExprPtr& e, const std::function<std::string(Var)>& name,
                                int& next_temporary);
/// Human-readable form for comments and `tasc task info`.
std::string to_text(const ExprPtr& e, const std::function<std::string(Var)>& name);

}  // namespace tasc::taskc
