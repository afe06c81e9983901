#include "expression.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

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
    throw TaskError(
        at, "expression '" + s_ + "' does not parse: " + what + " at column " + std::to_string(i_ + 1));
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
  ExprPtr sum() {
    ExprPtr e = product();
    for (;;) {
      if (eat('+'))
        e = add(e, product());
      else if (eat('-'))
        e = sub(e, product());
      else
        return e;
    }
  }
  ExprPtr product() {
    ExprPtr e = unary();
    for (;;) {
      if (eat('*'))
        e = mul(e, unary());
      else if (eat('/'))
        e = div(e, unary());
      else
        return e;
    }
  }
  ExprPtr unary() {
    if (eat('-')) return neg(unary());
    if (eat('+')) return unary();
    return power();
  }
  ExprPtr power() {
    ExprPtr base = primary();
    if (eat('^')) return pow(base, unary());
    return base;
  }
  ExprPtr primary() {
    skip();
    if (i_ >= s_.size()) fail("expression ends too early");
    char c = s_[i_];
    if (c == '(') {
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
  if (e->op == Expr::Op::Var) out.insert(e->var);
  for (const auto& a : e->args) collect_vars(a, out);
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

std::string render(const ExprPtr& e, const std::function<std::string(Var)>& name, bool cpp) {
  auto wrap = [&](const ExprPtr& child, int min_prec) {
    std::string s = render(child, name, cpp);
    bool negative_literal = child->is_num() && child->value < 0;
    return (precedence(*child) < min_prec || negative_literal) ? "(" + s + ")" : s;
  };
  switch (e->op) {
    case Expr::Op::Num: {
      if (!cpp && e->value == M_PI) return "pi";
      if (cpp) return number_literal(e->value);
      std::ostringstream s;
      s << e->value;
      return s.str();
    }
    case Expr::Op::Var: return name(e->var);
    case Expr::Op::Neg: return "-" + wrap(e->args[0], 4);
    case Expr::Op::Add: return wrap(e->args[0], 1) + " + " + wrap(e->args[1], 1);
    case Expr::Op::Sub: return wrap(e->args[0], 1) + " - " + wrap(e->args[1], 2);
    case Expr::Op::Mul: return wrap(e->args[0], 2) + " * " + wrap(e->args[1], 3);
    case Expr::Op::Div: return wrap(e->args[0], 2) + " / " + wrap(e->args[1], 3);
    case Expr::Op::Pow:
      if (cpp && e->args[1]->is_num(2)) {
        std::string b = wrap(e->args[0], 4);
        return "(" + b + " * " + b + ")";
      }
      if (cpp)
        return "std::pow(" + render(e->args[0], name, cpp) + ", " + render(e->args[1], name, cpp) + ")";
      return wrap(e->args[0], 4) + "^" + wrap(e->args[1], 4);
    case Expr::Op::Call: {
      std::string s = (cpp ? "std::" : "") + e->fn + "(";
      for (size_t i = 0; i < e->args.size(); ++i) s += (i ? ", " : "") + render(e->args[i], name, cpp);
      return s + ")";
    }
  }
  return "?";
}

}  // namespace

std::string to_cpp(const ExprPtr& e, const std::function<std::string(Var)>& name) {
  return render(e, name, true);
}

std::string to_text(const ExprPtr& e, const std::function<std::string(Var)>& name) {
  return render(e, name, false);
}

}  // namespace tasc::taskc
