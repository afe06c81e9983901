#include "expression.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace tasc::taskc {

namespace {

ExprPtr make(Expr::Op op, std::vector<ExprPtr> args) {
  auto e = std::make_shared<Expr>();
  e->op = op;
  e->args = std::move(args);
  return e;
}

struct FunctionInfo {
  int arity;
  double (*eval1)(double);
};

const std::map<std::string, FunctionInfo>& functions() {
  static const std::map<std::string, FunctionInfo> f = {
      {"sin", {1, [](double x) { return std::sin(x); }}},
      {"cos", {1, [](double x) { return std::cos(x); }}},
      {"tan", {1, [](double x) { return std::tan(x); }}},
      {"asin", {1, [](double x) { return std::asin(x); }}},
      {"acos", {1, [](double x) { return std::acos(x); }}},
      {"atan", {1, [](double x) { return std::atan(x); }}},
      {"sqrt", {1, [](double x) { return std::sqrt(x); }}},
      {"exp", {1, [](double x) { return std::exp(x); }}},
      {"log", {1, [](double x) { return std::log(x); }}},
      {"atan2", {2, nullptr}},
  };
  return f;
}

}  // namespace

ExprPtr num(double v) {
  auto e = std::make_shared<Expr>();
  e->op = Expr::Op::Num;
  e->value = v;
  return e;
}

ExprPtr var(Var v) {
  auto e = std::make_shared<Expr>();
  e->op = Expr::Op::Var;
  e->var = v;
  return e;
}

ExprPtr neg(ExprPtr a) {
  if (a->is_num()) return num(-a->value);
  if (a->op == Expr::Op::Neg) return a->args[0];
  return make(Expr::Op::Neg, {a});
}

ExprPtr add(ExprPtr a, ExprPtr b) {
  if (a->is_num() && b->is_num()) return num(a->value + b->value);
  if (a->is_num(0)) return b;
  if (b->is_num(0)) return a;
  if (b->op == Expr::Op::Neg) return sub(a, b->args[0]);
  if (b->is_num() && b->value < 0) return sub(a, num(-b->value));
  return make(Expr::Op::Add, {a, b});
}

ExprPtr sub(ExprPtr a, ExprPtr b) {
  if (a->is_num() && b->is_num()) return num(a->value - b->value);
  if (b->is_num(0)) return a;
  if (a->is_num(0)) return neg(b);
  if (b->op == Expr::Op::Neg) return add(a, b->args[0]);
  return make(Expr::Op::Sub, {a, b});
}

ExprPtr mul(ExprPtr a, ExprPtr b) {
  if (a->is_num() && b->is_num()) return num(a->value * b->value);
  if (a->is_num(0) || b->is_num(0)) return num(0);
  if (a->is_num(1)) return b;
  if (b->is_num(1)) return a;
  if (a->is_num(-1)) return neg(b);
  if (b->is_num(-1)) return neg(a);
  if (a->op == Expr::Op::Neg) return neg(mul(a->args[0], b));
  if (b->op == Expr::Op::Neg) return neg(mul(a, b->args[0]));
  return make(Expr::Op::Mul, {a, b});
}

ExprPtr div(ExprPtr a, ExprPtr b) {
  if (a->is_num() && b->is_num() && b->value != 0) return num(a->value / b->value);
  if (a->is_num(0)) return num(0);
  if (b->is_num(1)) return a;
  if (a->op == Expr::Op::Neg) return neg(div(a->args[0], b));
  return make(Expr::Op::Div, {a, b});
}

ExprPtr pow(ExprPtr a, ExprPtr b) {
  if (a->is_num() && b->is_num()) return num(std::pow(a->value, b->value));
  if (b->is_num(1)) return a;
  if (b->is_num(0)) return num(1);
  return make(Expr::Op::Pow, {a, b});
}

ExprPtr call(const std::string& fn, std::vector<ExprPtr> args) {
  const auto& info = functions().at(fn);
  bool all_num = true;
  for (const auto& a : args) all_num = all_num && a->is_num();
  if (all_num) {
    if (info.eval1) return num(info.eval1(args[0]->value));
    if (fn == "atan2") return num(std::atan2(args[0]->value, args[1]->value));
  }
  auto e = make(Expr::Op::Call, std::move(args));
  std::const_pointer_cast<Expr>(e)->fn = fn;
  return e;
}

// ---------------------------------------------------------------------------------------
// Parser: recursive descent, precedence  + -  <  * /  <  unary -  <  ^ (right assoc.)

namespace {

class Parser {
 public:
  Parser(const std::string& text, const SourceLocation& where, const NameResolver& resolve)
      : s_(text), where_(where), resolve_(resolve) {}

  ExprPtr parse() {
    if (s_.size() > limits::kExpressionBytes)
      fail("the expression has " + std::to_string(s_.size()) + " characters, more than the limit of " +
           std::to_string(limits::kExpressionBytes));
    skip();
    if (i_ >= s_.size()) fail("empty expression");
    ExprPtr e = sum();
    skip();
    if (i_ < s_.size()) fail(std::string("unexpected '") + s_[i_] + "'");
    return e;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    SourceLocation at = where_;
    at.column += static_cast<int>(i_);
    throw TaskError(at, "expression '" + excerpt(s_) + "' does not parse: " + what + " at column " +
                            std::to_string(i_ + 1));
  }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool eat(char c) {
    skip();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  // Sums and products are read iteratively. Up to kChain operands fold left to right as
  // written; a longer chain is combined as a balanced tree, so that its depth (and every
  // recursion over it: derivatives, code generation) grows with the logarithm of its length.
  static constexpr size_t kChain = 16;

  template <class Combine>
  static ExprPtr fold(const std::vector<ExprPtr>& xs, size_t lo, size_t hi, const Combine& combine) {
    if (hi - lo <= kChain) {
      ExprPtr e = xs[lo];
      for (size_t i = lo + 1; i < hi; ++i) e = combine(e, xs[i]);
      return e;
    }
    const size_t mid = lo + (hi - lo) / 2;
    return combine(fold(xs, lo, mid, combine), fold(xs, mid, hi, combine));
  }

  ExprPtr sum() {
    // a - b is a + (-b): the smart constructors turn it back into a subtraction.
    std::vector<ExprPtr> terms{product()};
    for (;;) {
      if (eat('+'))
        terms.push_back(product());
      else if (eat('-'))
        terms.push_back(neg(product()));
      else
        break;
    }
    return fold(terms, 0, terms.size(), add);
  }
  ExprPtr product() {
    std::vector<ExprPtr> factors{unary()}, divisors;
    std::vector<std::pair<bool, ExprPtr>> in_order;  // (divide, operand), for short chains
    in_order.emplace_back(false, factors.back());
    for (;;) {
      if (eat('*')) {
        factors.push_back(unary());
        in_order.emplace_back(false, factors.back());
      } else if (eat('/')) {
        divisors.push_back(unary());
        in_order.emplace_back(true, divisors.back());
      } else {
        break;
      }
    }
    if (in_order.size() <= kChain) {
      ExprPtr e = in_order[0].second;
      for (size_t i = 1; i < in_order.size(); ++i)
        e = in_order[i].first ? div(e, in_order[i].second) : mul(e, in_order[i].second);
      return e;
    }
    ExprPtr e = fold(factors, 0, factors.size(), mul);
    if (!divisors.empty()) e = div(e, fold(divisors, 0, divisors.size(), mul));
    return e;
  }
  ExprPtr unary() {
    // Any number of signs, counted (not recursed): "- - -x" is -x.
    bool negative = false;
    for (;;) {
      if (eat('-'))
        negative = !negative;
      else if (!eat('+'))
        break;
    }
    ExprPtr e = power();
    return negative ? neg(e) : e;
  }
  ExprPtr power() {
    ExprPtr base = primary();
    if (!eat('^')) return base;
    Nesting level(*this);  // a^b^c is a^(b^c): each '^' nests one level deeper
    return pow(base, unary());
  }

  /// One level of (), f() or ^; more than limits::kExpressionDepth is an error.
  struct Nesting {
    explicit Nesting(Parser& p) : p_(p) {
      if (++p_.depth_ > limits::kExpressionDepth)
        p_.fail("nested deeper than " + std::to_string(limits::kExpressionDepth) +
                " levels of parentheses, function calls and powers (the limit)");
    }
    ~Nesting() { --p_.depth_; }
    Nesting(const Nesting&) = delete;
    Nesting& operator=(const Nesting&) = delete;
    Parser& p_;
  };

  ExprPtr primary() {
    skip();
    if (i_ >= s_.size()) fail("expression ends too early");
    char c = s_[i_];
    if (c == '(') {
      Nesting level(*this);
      ++i_;
      ExprPtr e = sum();
      if (!eat(')')) fail("missing ')'");
      return e;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      const char* begin = s_.c_str() + i_;
      char* end = nullptr;
      double v = std::strtod(begin, &end);
      if (end == begin) fail("bad number");
      i_ += static_cast<size_t>(end - begin);
      return num(v);
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t start = i_;
      while (i_ < s_.size() &&
             (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' || s_[i_] == '.'))
        ++i_;
      std::string name = s_.substr(start, i_ - start);
      if (name.back() == '.') fail("name '" + name + "' ends with '.'");
      skip();
      if (i_ < s_.size() && s_[i_] == '(') {
        auto f = functions().find(name);
        if (f == functions().end()) {
          i_ = start;
          fail("unknown function '" + name + "'");
        }
        Nesting level(*this);
        ++i_;
        std::vector<ExprPtr> args;
        if (!eat(')')) {
          do args.push_back(sum());
          while (eat(','));
          if (!eat(')')) fail("missing ')' after arguments of " + name);
        }
        if (static_cast<int>(args.size()) != f->second.arity)
          fail(name + " takes " + std::to_string(f->second.arity) + " argument(s), got " +
               std::to_string(args.size()));
        return call(name, std::move(args));
      }
      if (name == "pi") return num(M_PI);
      SourceLocation at = where_;
      at.column += static_cast<int>(start);
      return resolve_(name, at);
    }
    fail(std::string("unexpected '") + c + "'");
  }

  const std::string& s_;
  SourceLocation where_;
  const NameResolver& resolve_;
  size_t i_ = 0;
  int depth_ = 0;
};

}  // namespace

ExprPtr parse_expression(const std::string& text, const SourceLocation& where, const NameResolver& resolve) {
  return Parser(text, where, resolve).parse();
}

// ---------------------------------------------------------------------------------------

ExprPtr derivative(const ExprPtr& e, Var v) {
  using Op = Expr::Op;
  const auto& a = e->args;
  switch (e->op) {
    case Op::Num: return num(0);
    case Op::Var: return num(e->var == v ? 1 : 0);
    case Op::Neg: return neg(derivative(a[0], v));
    case Op::Add: return add(derivative(a[0], v), derivative(a[1], v));
    case Op::Sub: return sub(derivative(a[0], v), derivative(a[1], v));
    case Op::Mul: return add(mul(derivative(a[0], v), a[1]), mul(a[0], derivative(a[1], v)));
    case Op::Div: {
      ExprPtr da = derivative(a[0], v), db = derivative(a[1], v);
      return sub(div(da, a[1]), div(mul(a[0], db), mul(a[1], a[1])));
    }
    case Op::Pow: {
      ExprPtr da = derivative(a[0], v), db = derivative(a[1], v);
      if (db->is_num(0)) return mul(mul(a[1], pow(a[0], sub(a[1], num(1)))), da);
      return mul(e, add(mul(db, call("log", {a[0]})), div(mul(a[1], da), a[0])));
    }
    case Op::Call: {
      ExprPtr x = a[0], dx = derivative(x, v);
      if (e->fn == "atan2") {
        ExprPtr y = a[0], xx = a[1], dy = dx, dxx = derivative(xx, v);
        return div(sub(mul(xx, dy), mul(y, dxx)), add(mul(xx, xx), mul(y, y)));
      }
      if (dx->is_num(0)) return num(0);
      if (e->fn == "sin") return mul(call("cos", {x}), dx);
      if (e->fn == "cos") return neg(mul(call("sin", {x}), dx));
      if (e->fn == "tan") {
        ExprPtr c = call("cos", {x});
        return div(dx, mul(c, c));
      }
      if (e->fn == "asin") return div(dx, call("sqrt", {sub(num(1), mul(x, x))}));
      if (e->fn == "acos") return neg(div(dx, call("sqrt", {sub(num(1), mul(x, x))})));
      if (e->fn == "atan") return div(dx, add(num(1), mul(x, x)));
      if (e->fn == "sqrt") return div(dx, mul(num(2), e));
      if (e->fn == "exp") return mul(e, dx);
      if (e->fn == "log") return div(dx, x);
      break;
    }
  }
  throw std::logic_error("derivative: unhandled expression");
}

void collect_vars(const ExprPtr& e, std::set<Var>& out) {
  // Each node once: derivatives share subexpressions, a tree walk would repeat them.
  std::unordered_set<const Expr*> seen{e.get()};
  std::vector<const Expr*> todo{e.get()};
  while (!todo.empty()) {
    const Expr* x = todo.back();
    todo.pop_back();
    if (x->op == Expr::Op::Var) out.insert(x->var);
    for (const auto& a : x->args)
      if (seen.insert(a.get()).second) todo.push_back(a.get());
  }
}

const char* non_finite_part(const ExprPtr& e) {
  // Constant parts fold to numbers; what does not fold divides by zero, and a folded
  // number can still be infinite or NaN (1e999, exp(1000), sqrt(-1)).
  std::unordered_map<const Expr*, bool> has_vars;
  const char* why = nullptr;
  std::function<bool(const Expr&)> visit = [&](const Expr& x) -> bool {
    if (auto it = has_vars.find(&x); it != has_vars.end()) return it->second;
    bool v = false;
    if (x.op == Expr::Op::Num) {
      if (!std::isfinite(x.value) && !why) why = "has a constant part that is not finite";
    } else if (x.op == Expr::Op::Var) {
      v = true;
    } else {
      for (const auto& a : x.args) v = visit(*a) || v;
      if ((!v || (x.op == Expr::Op::Div && x.args[1]->is_num(0))) && !why) why = "divides by zero";
    }
    has_vars.emplace(&x, v);
    return v;
  };
  visit(*e);
  return why;
}

bool depends_on_coordinates(const ExprPtr& e) {
  std::set<Var> vars;
  collect_vars(e, vars);
  for (const Var& v : vars)
    if (v.kind != VarKind::Tunable) return true;
  return false;
}

double constant_value(const ExprPtr& e) {
  if (!e->is_num()) throw std::logic_error("constant_value: expression has variables");
  return e->value;
}

namespace {

std::string number_literal(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

int precedence(const Expr& e) {
  switch (e.op) {
    case Expr::Op::Add:
    case Expr::Op::Sub: return 1;
    case Expr::Op::Mul:
    case Expr::Op::Div: return 2;
    case Expr::Op::Neg: return 3;
    default: return 4;
  }
}

/// Appends the text of an expression to one string (linear in the output). Nodes in
/// `named` are written as their name (a temporary of the generated code).
class Renderer {
 public:
  Renderer(const std::function<std::string(Var)>& name, bool cpp,
           const std::unordered_map<const Expr*, std::string>* named = nullptr)
      : name_(name), cpp_(cpp), named_(named) {}

  void render(const Expr& e, std::string& out) const {
    if (named_) {
      if (auto it = named_->find(&e); it != named_->end()) {
        out += it->second;
        return;
      }
    }
    const auto& a = e.args;
    switch (e.op) {
      case Expr::Op::Num: {
        if (!cpp_ && e.value == M_PI) {
          out += "pi";
        } else if (cpp_) {
          out += number_literal(e.value);
        } else {
          std::ostringstream s;
          s << e.value;
          out += s.str();
        }
        return;
      }
      case Expr::Op::Var: out += name_(e.var); return;
      case Expr::Op::Neg:
        out += '-';
        child(*a[0], 4, out);
        return;
      case Expr::Op::Add: binary(e, 1, " + ", 1, out); return;
      case Expr::Op::Sub: binary(e, 1, " - ", 2, out); return;
      case Expr::Op::Mul: binary(e, 2, " * ", 3, out); return;
      case Expr::Op::Div: binary(e, 2, " / ", 3, out); return;
      case Expr::Op::Pow:
        if (cpp_ && a[1]->is_num(2)) {
          out += '(';
          child(*a[0], 4, out);
          out += " * ";
          child(*a[0], 4, out);
          out += ')';
        } else if (cpp_) {
          out += "std::pow(";
          render(*a[0], out);
          out += ", ";
          render(*a[1], out);
          out += ')';
        } else {
          binary(e, 4, "^", 4, out);
        }
        return;
      case Expr::Op::Call:
        if (cpp_) out += "std::";
        out += e.fn;
        out += '(';
        for (size_t i = 0; i < a.size(); ++i) {
          if (i) out += ", ";
          render(*a[i], out);
        }
        out += ')';
        return;
    }
    out += '?';
  }

 private:
  bool atomic(const Expr& c) const { return named_ && named_->count(&c); }
  void child(const Expr& c, int min_prec, std::string& out) const {
    const bool parens = !atomic(c) && (precedence(c) < min_prec || (c.is_num() && c.value < 0));
    if (parens) out += '(';
    render(c, out);
    if (parens) out += ')';
  }
  void binary(const Expr& e, int left_prec, const char* op, int right_prec, std::string& out) const {
    child(*e.args[0], left_prec, out);
    out += op;
    child(*e.args[1], right_prec, out);
  }

  const std::function<std::string(Var)>& name_;
  bool cpp_;
  const std::unordered_map<const Expr*, std::string>* named_;
};

}  // namespace

std::string to_cpp(const ExprPtr& e, const std::function<std::string(Var)>& name) {
  std::string out;
  Renderer(name, true).render(*e, out);
  return out;
}

std::string to_text(const ExprPtr& e, const std::function<std::string(Var)>& name) {
  std::string out;
  Renderer(name, false).render(*e, out);
  return out;
}

CppStatements to_cpp_statements(const ExprPtr& e, const std::function<std::string(Var)>& name,
                                int& next_temporary) {
  // Uses of each node in the DAG (x^2 is written x * x: its base counts twice).
  std::unordered_map<const Expr*, int> uses{{e.get(), 1}};
  std::vector<const Expr*> todo{e.get()};
  while (!todo.empty()) {
    const Expr* x = todo.back();
    todo.pop_back();
    for (const auto& a : x->args) {
      const int extra = (x->op == Expr::Op::Pow && x->args[1]->is_num(2) && a == x->args[0]) ? 2 : 1;
      if ((uses[a.get()] += extra) == extra) todo.push_back(a.get());
    }
  }
  // Bottom-up: a node used more than once, or whose inline text would nest deeper than
  // kInlineDepth, becomes a temporary; every node is written once.
  constexpr int kInlineDepth = 12;
  CppStatements out;
  std::unordered_map<const Expr*, std::string> named;
  std::unordered_map<const Expr*, int> depth;
  const Renderer renderer(name, true, &named);
  std::function<int(const Expr&)> visit = [&](const Expr& x) -> int {
    if (auto it = depth.find(&x); it != depth.end()) return it->second;
    int d = 0;
    for (const auto& a : x.args) d = std::max(d, visit(*a) + 1);
    const bool leaf = x.op == Expr::Op::Num || x.op == Expr::Op::Var;
    if (!leaf && &x != e.get() && (uses[&x] > 1 || d >= kInlineDepth)) {
      std::string t = "e" + std::to_string(next_temporary++);
      std::string line = "const double " + t + " = ";
      renderer.render(x, line);
      out.temporaries.push_back(line + ";");
      named.emplace(&x, std::move(t));
      d = 0;
    }
    depth.emplace(&x, d);
    return d;
  };
  visit(*e);
  renderer.render(*e, out.value);
  return out;
}

}  // namespace tasc::taskc
