#include "codegen.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

namespace tasc::taskc {

namespace {

using Kind = Elementary::Kind;

std::string lit(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\', out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (u < 0x20 || u == 0x7f) {  // other control characters: three-digit octal escapes
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// Text for a // comment: one line (control characters become spaces, no backslash to
/// continue it), at most 400 characters.
std::string comment(const std::string& s) {
  std::string out;
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    out += (u < 0x20 || u == 0x7f) ? ' ' : c == '\\' ? '/' : c;
    if (out.size() >= 400) {
      out += "...";
      break;
    }
  }
  return out;
}

std::string identifier(const std::string& name) {
  std::string s;
  for (char c : name) s += (c == '.') ? '_' : c;
  return s;
}

/// Dead-code elimination of generated straight-line code: drops every `const double`
/// line whose names nothing kept reads (the chain walks compute all twelve entries of each
/// pose; a loop's value needs only some). A kept line that defines a name nothing reads
/// (one of a cos/sin pair) gets [[maybe_unused]].
std::string prune(const std::string& text) {
  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) lines.push_back(line);
  }
  auto identifiers = [](const std::string& s, size_t from, std::set<std::string>& out) {
    for (size_t i = from; i < s.size();) {
      if (std::isalpha(static_cast<unsigned char>(s[i])) || s[i] == '_') {
        size_t j = i;
        while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_')) ++j;
        out.insert(s.substr(i, j - i));
        i = j;
      } else {
        ++i;
      }
    }
  };
  const std::string def = "const double ";
  std::set<std::string> live;
  std::vector<std::string> kept;
  for (size_t n = lines.size(); n-- > 0;) {
    const std::string& line = lines[n];
    const size_t start = line.find_first_not_of(' ');
    if (start == std::string::npos || line.compare(start, def.size(), def) != 0) {
      if (start == std::string::npos || line.compare(start, 2, "//") != 0) identifiers(line, 0, live);
      kept.push_back(line);
      continue;
    }
    // const double a = ..., b = ...;  (names at depth 0, after "const double " or ", ")
    std::vector<std::string> names;
    size_t i = start + def.size();
    int depth = 0;
    bool expect_name = true;
    std::string rhs;
    for (; i < line.size(); ++i) {
      const char c = line[i];
      if (expect_name) {
        size_t j = i;
        while (j < line.size() && (std::isalnum(static_cast<unsigned char>(line[j])) || line[j] == '_')) ++j;
        names.push_back(line.substr(i, j - i));
        i = line.find('=', j);
        expect_name = false;
        continue;
      }
      if (c == '(') ++depth;
      if (c == ')') --depth;
      if (c == ',' && depth == 0) {
        expect_name = true;
        i = line.find_first_not_of(' ', i + 1) - 1;
      }
    }
    bool any = false, all = true;
    for (const auto& nm : names) {
      if (live.count(nm))
        any = true;
      else
        all = false;
    }
    if (!any) continue;
    identifiers(line, start + def.size(), live);
    kept.push_back(all ? line : line.substr(0, start) + "[[maybe_unused]] " + line.substr(start));
  }
  std::string out;
  for (size_t n = kept.size(); n-- > 0;) out += kept[n] + "\n";
  return out;
}

const char* axis_name(int a) {
  return a == 0 ? "x" : a == 1 ? "y" : "z";
}

class Generator {
 public:
  explicit Generator(const TaskSpec& spec) : s_(spec) {}

  GeneratedCode run() {
    GeneratedCode out;
    out.header = header();
    out.files.push_back({s_.name + ".hpp", out.header});
    sources(out);
    for (const auto& [file, text] : out.files)
      if (file.size() > 4 && file.substr(file.size() - 4) == ".cpp") out.source += text;
    return out;
  }

 private:
  std::string cpp_var(Var v) const {
    static const char* arrays[4] = {"q", "f", "u", "P"};
    return std::string(arrays[static_cast<int>(v.kind)]) + "[" + std::to_string(v.index) + "]";
  }
  /// C++ for `e`; the temporaries it needs are queued (indented by `indent`) for flush().
  std::string code(const ExprPtr& e, const char* indent = "  ") {
    CppStatements c = to_cpp_statements(
        e, [this](Var v) { return cpp_var(v); }, next_temporary_);
    for (const auto& t : c.temporaries) pending_ += indent + t + "\n";
    return c.value;
  }
  /// Writes the queued temporaries, before the statement that uses them.
  void flush(std::ostringstream& o) {
    o << pending_;
    pending_.clear();
  }
  std::string text(const ExprPtr& e) const {
    return to_text(e, [this](Var v) { return s_.var_name(v); });
  }
  std::string dims() const {
    std::ostringstream d;
    d << "tasc::TaskDimensions<" << s_.size(VarKind::Robot) << ", " << s_.size(VarKind::Feature) << ", "
      << s_.size(VarKind::Uncertainty) << ", " << s_.outputs.size() << ", " << s_.measurements.size() << ", "
      << s_.tunable_count << ", " << s_.loops.size() << ">";
    return d.str();
  }

  // ----- header ------------------------------------------------------------------------
  std::string header() {
    std::ostringstream h;
    h << "// Generated by tasc-taskc from " << comment(s_.source_file) << ".\n"
      << "// Do not edit: edit the task file; the build regenerates this file when it changes.\n"
      << "#pragma once\n\n#include <tasc/task.hpp>\n\n"
      << "namespace tasc::tasks::" << s_.name << " {\n\n";
    if (!s_.description.empty()) h << "/// " << comment(s_.description) << "\n";
    h << "struct Task : " << dims() << " {\n"
      << "  static constexpr const char* name = " << quote(s_.name) << ";\n\n";
    auto index_enum = [&](const char* type, const std::vector<std::string>& names) {
      // No enum at all when there are no names: ISO C++ forbids an empty unnamed enum.
      h << "  struct " << type << " {";
      if (!names.empty()) {
        h << "\n    enum : int {";
        for (size_t i = 0; i < names.size(); ++i)
          h << (i ? "," : "") << "\n      " << identifier(names[i]) << " = " << i;
        h << "\n    };\n  ";
      }
      h << "};\n";
    };
    const char* kinds[3] = {"RobotIndex", "FeatureIndex", "UncertaintyIndex"};
    for (int k = 0; k < 3; ++k) {
      std::vector<std::string> n;
      for (const auto& c : s_.coords[k]) n.push_back(c.name);
      index_enum(kinds[k], n);
    }
    std::vector<std::string> pn, yn, zn;
    for (const auto& p : s_.parameters)
      if (p.tunable) pn.push_back(p.name);
    for (const auto& o : s_.outputs) yn.push_back(o.name);
    for (const auto& o : s_.measurements) zn.push_back(o.name);
    index_enum("ParameterIndex", pn);
    index_enum("OutputIndex", yn);
    index_enum("MeasurementIndex", zn);
    // Actuation (eq. (15)): with a differential drive the cart's three robot coordinates
    // are driven by two wheels, so there is one actuated velocity fewer than chi_q.
    const auto& dd = s_.drive;
    auto param_code = [&](const std::string& name) {
      for (const auto& p : s_.parameters)
        if (p.name == name) return p.tunable ? "P[" + std::to_string(p.index) + "]" : lit(p.value);
      return std::string("0.0");
    };
    h << "\n  static constexpr bool has_differential_drive = " << (dd.present ? "true" : "false") << ";\n"
      << "  static constexpr int drive_x = " << dd.x << ", drive_y = " << dd.y << ", drive_psi = " << dd.psi
      << ";\n"
      << "  /// Actuated velocities: the robot coordinates other than the cart's, then left and right "
         "wheel.\n"
      << "  static constexpr int na = nq" << (dd.present ? " - 1" : "") << ";\n"
      << "  static double wheel_radius([[maybe_unused]] const VectorP& P) { return "
      << (dd.present ? param_code(dd.radius) : "0.0") << "; }\n"
      << "  static double track([[maybe_unused]] const VectorP& P) { return "
      << (dd.present ? param_code(dd.track) : "0.0") << "; }\n\n";
    h << "  /// For each output, the measurement of the same name (-1: not measured).\n"
      << "  static constexpr std::array<int, " << s_.outputs.size() << "> output_measurement{{";
    for (size_t i = 0; i < s_.outputs.size(); ++i) {
      int m = -1;
      for (size_t j = 0; j < s_.measurements.size(); ++j)
        if (s_.measurements[j].name == s_.outputs[i].name) m = static_cast<int>(j);
      h << (i ? ", " : "") << m;
    }
    h << "}};\n";
    h << "  /// For each measurement, the robot coordinate it reads directly (its expression is that\n"
      << "  /// coordinate, e.g. the cart pose of eq. (14), read from chi_q), -1: a sensor's.\n"
      << "  static constexpr std::array<int, " << s_.measurements.size()
      << "> measurement_robot_coordinate{{";
    for (size_t j = 0; j < s_.measurements.size(); ++j) {
      const Expr& e = *s_.measurements[j].expr;
      const bool direct = e.op == Expr::Op::Var && e.var.kind == VarKind::Robot;
      h << (j ? ", " : "") << (direct ? e.var.index : -1);
    }
    h << "}};\n";
    h << "\n  static const tasc::TaskInfo& info();\n"
      << "  static VectorP default_parameters();\n\n"
      << "  static void loop_constraints(const VectorP& P, const VectorQ& q, const VectorF& f,\n"
      << "                               const VectorU& u, VectorL& l);\n"
      << "  static void loop_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f,\n"
      << "                             const VectorU& u, VectorL& l, LoopJacobians& J);\n"
      << "  /// l, L_q and the L_f blocks of loop_jacobians(); J.Lu is not written.\n"
      << "  static void loop_jacobians_qf(const VectorP& P, const VectorQ& q, const VectorF& f, const "
         "VectorU& u,\n"
      << "                                VectorL& l, LoopJacobians& J);\n"
      << "  static void feature_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f,\n"
      << "                                const VectorU& u, VectorL& l, FeatureBlocks& Lf);\n"
      << "  static void outputs(const VectorP& P, const VectorQ& q, const VectorF& f, VectorY& y);\n"
      << "  static void output_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f,\n"
      << "                               VectorY& y, OutputJacobians& F);\n"
      << "  static void measurements(const VectorP& P, const VectorQ& q, const VectorF& f, VectorZ& z);\n"
      << "  static void measurement_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f,\n"
      << "                                    VectorZ& z, MeasurementJacobians& H);\n"
      << "  /// Whether each measurement's model holds here (its 'domain' in the task file).\n"
      << "  static void measurement_domain(const VectorP& P, const VectorQ& q, const VectorF& f,\n"
      << "                                 std::array<bool, nz>& inside);\n"
      << "  /// chi_f of every loop with a direct solution, from the true chain (no iteration).\n"
      << "  /// Returns false if some loop has none or is degenerate here (its block is untouched).\n"
      << "  static bool features_direct(const VectorP& P, const VectorQ& q, const VectorU& u, VectorF& f);\n"
      << "};\n\n}  // namespace tasc::tasks::" << s_.name << "\n";
    return h.str();
  }

  // ----- source ------------------------------------------------------------------------
  std::string describe(const Elementary& e) const {
    switch (e.kind) {
      case Kind::Constant: return "constant";
      case Kind::Rotation:
        return comment(std::string("rot_") + axis_name(e.axis) + "(" + text(e.amount) + ")");
      case Kind::Translation:
        return comment(std::string("trans_") + axis_name(e.axis) + "(" + text(e.amount) + ")");
    }
    return "";
  }

  // ----- source: straight-line scalar code with constants folded at generation ----------
  //
  // Every pose of a chain walk is kept here as twelve symbolic scalars: a number known at
  // generation (exact 0, +-1 of an axis permutation, a folded constant) or the name of a
  // `const double` of the generated code. Products with known entries are folded, so an
  // identity start, a +-90 degree constant or a pure translation costs only what it changes.
  struct Sym {
    bool known = true;
    double c = 0;
    std::string n;
    static Sym k(double v) {
      Sym s;
      s.c = v == 0 ? 0.0 : v;  // no -0.0
      return s;
    }
    static Sym v(std::string name) {
      Sym s;
      s.known = false;
      s.n = std::move(name);
      return s;
    }
    bool is(double v) const { return known && c == v; }
  };
  struct Term {
    double sign;
    Sym a, b;  // sign * a * b
  };
  struct SPose {
    Sym R[3][3], p[3];
    SPose() {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R[r][c] = Sym::k(r == c ? 1.0 : 0.0);
      for (auto& x : p) x = Sym::k(0);
    }
  };
  /// A coordinate-dependent elementary of a walk: its axis and origin (rotation) or its
  /// direction (translation), in the frame the walk started in.
  struct Record {
    ExprPtr amount;  // of the elementary
    bool rotation = true;
    Sym w[3], o[3];
  };

  std::ostringstream* out_ = nullptr;  // where sum() writes its temporaries
  std::string indent_ = "  ";

  std::string num_text(double v) const { return lit(v); }
  std::string sym_text(const Sym& s) const { return s.known ? lit(s.c) : s.n; }

  /// Sum of sign * a * b over `terms` (plus `constant`), folded; one `const double` line
  /// unless the result is known or a single existing name.
  /// Folds sign * a * b over `terms` (plus `constant`): the result when it is known or a
  /// single existing name (`trivial`), else the C++ expression of the sum.
  std::string fold(const std::vector<Term>& terms, double constant, Sym& trivial, bool& is_trivial) const {
    double k = constant;
    std::string e;
    int n = 0;
    Sym single;
    bool single_plain = false;
    for (const Term& t : terms) {
      if (t.a.is(0) || t.b.is(0) || t.sign == 0) continue;
      if (t.a.known && t.b.known) {
        k += t.sign * t.a.c * t.b.c;
        continue;
      }
      double coef = t.sign;
      std::string v;
      bool plain = false;
      if (t.a.known) {
        coef *= t.a.c, v = t.b.n, plain = true;
      } else if (t.b.known) {
        coef *= t.b.c, v = t.a.n, plain = true;
      } else {
        v = t.a.n + " * " + t.b.n;
      }
      const double mag = std::abs(coef);
      e += coef < 0 ? " - " : " + ";
      if (mag != 1) e += num_text(mag) + " * ";
      e += v;
      if (n++ == 0) single = Sym::v(v), single_plain = plain && coef == 1;
    }
    is_trivial = n == 0 || (n == 1 && k == 0 && single_plain);
    if (n == 0) trivial = Sym::k(k);
    if (is_trivial) {
      if (n) trivial = single;
      return sym_text(trivial);
    }
    if (k != 0) e += (k < 0 ? " - " : " + ") + num_text(std::abs(k));
    return e.rfind(" + ", 0) == 0 ? e.substr(3) : "-" + e.substr(3);
  }
  /// The sum as a symbol: one `const double` line unless it is trivial.
  Sym sum(const std::vector<Term>& terms, double constant = 0) {
    Sym trivial;
    bool is_trivial = false;
    const std::string e = fold(terms, constant, trivial, is_trivial);
    return is_trivial ? trivial : named(e);
  }
  /// The sum as C++ text, no line emitted.
  std::string sum_text(const std::vector<Term>& terms) const {
    Sym trivial;
    bool is_trivial = false;
    return fold(terms, 0, trivial, is_trivial);
  }
  Sym named(const std::string& expr) {
    const std::string name = "t" + std::to_string(next_scalar_++);
    *out_ << indent_ << "const double " << name << " = " << expr << ";\n";
    return Sym::v(name);
  }
  static Term term(double sign, const Sym& a, const Sym& b = Sym::k(1)) { return Term{sign, a, b}; }

  /// The amount of an elementary as a symbol and a sign: a coordinate (or its negation)
  /// directly, anything else as one named temporary.
  std::pair<Sym, double> amount(const ExprPtr& e) {
    if (e->op == Expr::Op::Var) return {Sym::v(cpp_var(e->var)), 1.0};
    if (e->op == Expr::Op::Neg && e->args[0]->op == Expr::Op::Var)
      return {Sym::v(cpp_var(e->args[0]->var)), -1.0};
    if (e->is_num()) return {Sym::k(e->value), 1.0};
    const std::string c = code(e, indent_.c_str());
    flush(*out_);
    return {named(c), 1.0};
  }

  void rotate(SPose& T, int axis, const ExprPtr& angle) {
    auto [a, sign] = amount(angle);
    Sym c, s;
    if (a.known) {
      c = Sym::k(std::cos(a.c)), s = Sym::k(sign * std::sin(a.c));
      sign = 1;
    } else {
      const std::string id = std::to_string(next_scalar_++);
      *out_ << indent_ << "const double c" << id << " = std::cos(" << a.n << "), s" << id << " = std::sin("
            << a.n << ");\n";
      c = Sym::v("c" + id), s = Sym::v("s" + id);
    }
    // T <- T * Rot_axis: columns (i, j) with (i, j, axis) cyclic mix, as Pose::rotate_columns.
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    for (int r = 0; r < 3; ++r) {
      const Sym ci = T.R[r][i], cj = T.R[r][j];
      T.R[r][i] = sum({term(1, ci, c), term(sign, cj, s)});
      T.R[r][j] = sum({term(1, cj, c), term(-sign, ci, s)});
    }
  }
  void translate(SPose& T, int axis, const ExprPtr& distance) {
    auto [d, sign] = amount(distance);
    for (int r = 0; r < 3; ++r) T.p[r] = sum({term(1, T.p[r]), term(sign, T.R[r][axis], d)});
  }
  void multiply_constant(SPose& T, const Pose<double>& C) {
    SPose out;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        out.R[r][c] = sum({term(1, T.R[r][0], Sym::k(C.R(0, c))), term(1, T.R[r][1], Sym::k(C.R(1, c))),
                           term(1, T.R[r][2], Sym::k(C.R(2, c)))});
      out.p[r] = sum({term(1, T.p[r]), term(1, T.R[r][0], Sym::k(C.p(0))), term(1, T.R[r][1], Sym::k(C.p(1))),
                      term(1, T.R[r][2], Sym::k(C.p(2)))});
    }
    T = out;
  }
  static void compose_into(SPose& out, const SPose& A, const SPose& B, Generator& g) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        out.R[r][c] = g.sum(
            {term(1, A.R[r][0], B.R[0][c]), term(1, A.R[r][1], B.R[1][c]), term(1, A.R[r][2], B.R[2][c])});
      out.p[r] = g.sum({term(1, A.p[r]), term(1, A.R[r][0], B.p[0]), term(1, A.R[r][1], B.p[1]),
                        term(1, A.R[r][2], B.p[2])});
    }
  }
  /// Whether elementary `e` depends on a coordinate that the Jacobians take (not a tunable
  /// parameter).
  static bool has_coordinates(const Elementary& e) {
    if (e.kind == Kind::Constant) return false;
    std::set<Var> vars;
    collect_vars(e.amount, vars);
    for (const Var& v : vars)
      if (v.kind != VarKind::Tunable) return true;
    return false;
  }
  static bool only_uncertainty(const ExprPtr& amount) {
    std::set<Var> vars;
    collect_vars(amount, vars);
    for (const Var& v : vars)
      if (v.kind != VarKind::Tunable && v.kind != VarKind::Uncertainty) return false;
    return true;
  }
  /// Walks ch[from, to) on T, one comment per elementary; records the coordinate-dependent
  /// ones when `records` is given.
  void walk(SPose& T, const Chain& ch, size_t from, size_t to, std::vector<Record>* records) {
    for (size_t k = from; k < to; ++k) {
      const Elementary& e = ch[k];
      *out_ << indent_ << "// " << comment(describe(e) + ": " + e.origin) << "\n";
      if (e.kind == Kind::Constant) {
        multiply_constant(T, e.constant);
        continue;
      }
      if (e.kind == Kind::Rotation)
        rotate(T, e.axis, e.amount);
      else
        translate(T, e.axis, e.amount);
      if (!records || !has_coordinates(e)) continue;
      Record rec;
      rec.amount = e.amount;
      rec.rotation = e.kind == Kind::Rotation;
      for (int r = 0; r < 3; ++r) rec.w[r] = T.R[r][e.axis], rec.o[r] = T.p[r];
      records->push_back(rec);
    }
  }
  std::array<Sym, 3> cross(const Sym a[3], const Sym b[3]) {
    return {sum({term(1, a[1], b[2]), term(-1, a[2], b[1])}),
            sum({term(1, a[2], b[0]), term(-1, a[0], b[2])}),
            sum({term(1, a[0], b[1]), term(-1, a[1], b[0])})};
  }

  // ----- sharing: the prefix and suffix all loops have in common ----------------------
  static bool same(const Elementary& a, const Elementary& b, const Generator& g) {
    if (a.kind != b.kind || a.axis != b.axis) return false;
    if (a.kind == Kind::Constant) return a.constant.R == b.constant.R && a.constant.p == b.constant.p;
    auto name = [&g](Var v) { return g.cpp_var(v); };
    return to_cpp(a.amount, name) == to_cpp(b.amount, name);
  }
  static bool has_features(const Elementary& e) {
    if (e.kind == Kind::Constant) return false;
    std::set<Var> vars;
    collect_vars(e.amount, vars);
    for (const Var& v : vars)
      if (v.kind == VarKind::Feature) return true;
    return false;
  }
  /// np_: the length of the prefix every loop starts with, ns_: of the suffix every loop
  /// ends with (never a feature coordinate: those are a loop's own). Needs two loops.
  void find_shared() {
    np_ = ns_ = 0;
    if (s_.loops.size() < 2) return;
    size_t shortest = s_.loops[0].chain.size();
    for (const auto& l : s_.loops) shortest = std::min(shortest, l.chain.size());
    auto all_same = [&](auto index) {
      const Elementary& e0 = s_.loops[0].chain[index(s_.loops[0].chain)];
      if (has_features(e0)) return false;
      for (const auto& l : s_.loops)
        if (!same(l.chain[index(l.chain)], e0, *this)) return false;
      return true;
    };
    while (np_ < shortest && all_same([&](const Chain&) { return np_; })) ++np_;
    while (np_ + ns_ < shortest && all_same([&](const Chain& c) { return c.size() - 1 - ns_; })) ++ns_;
  }

  /// The shared poses and columns as the per-loop code sees them: known numbers, or
  /// `sh.v[i]` slots that the shared function fills.
  struct SharedSyms {
    SPose A, B;               // prefix pose (in the world), suffix pose (in its start)
    std::vector<Record> pre;  // prefix records, world frame; o holds o x w
    /// The suffix's columns, in the suffix's start frame, in sh.sc[index] as (dp_x, dw_x, dp_y,
    /// dw_y, dp_z, dw_z) (dp of the suffix end); the first n_sq are not uncertainty columns.
    struct Column {
      Var v;
      ExprPtr coef;  // the chain rule's factor; null: folded into the column (a number)
      int index;
    };
    std::vector<Column> scols;
    int n_sq = 0;
    int slots = 0;
  };
  Sym slot(const Sym& s, SharedSyms& sh) {
    if (s.known) return s;
    const std::string name = "sh.v[" + std::to_string(sh.slots++) + "]";
    *out_ << indent_ << name << " = " << s.n << ";\n";
    return Sym::v(name);
  }

  /// The body of shared_values (jacobians = false) or shared_jacobians; returns the slots.
  SharedSyms emit_shared(std::ostringstream& o, bool jacobians) {
    SharedSyms sh;
    out_ = &o;
    const Chain& ch = s_.loops.empty() ? Chain{} : s_.loops[0].chain;
    SPose A, B;
    std::vector<Record> pre, suf;
    if (np_) o << "  // The prefix all loops start with (world frame):\n";
    walk(A, ch, 0, np_, jacobians ? &pre : nullptr);
    if (ns_) o << "  // The suffix all loops end with (in the frame it starts in):\n";
    walk(B, ch, ch.size() - ns_, ch.size(), jacobians ? &suf : nullptr);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) sh.A.R[r][c] = slot(A.R[r][c], sh);
      sh.A.p[r] = slot(A.p[r], sh);
    }
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) sh.B.R[r][c] = slot(B.R[r][c], sh);
      sh.B.p[r] = slot(B.p[r], sh);
    }
    if (!jacobians) return sh;
    auto columns = [&](bool uncertainty) {
      for (const Record& rec : pre) {
        if (only_uncertainty(rec.amount) != uncertainty) continue;
        Record x = rec;
        if (rec.rotation) {
          const auto m = cross(rec.o, rec.w);  // o x w: dp = w x p + o x w in each loop
          for (int r = 0; r < 3; ++r) x.o[r] = slot(m[r], sh);
        }
        for (int r = 0; r < 3; ++r) x.w[r] = slot(rec.w[r], sh);
        sh.pre.push_back(x);
      }
      for (const Record& rec : suf) {
        std::set<Var> vars;
        collect_vars(rec.amount, vars);
        std::array<Sym, 3> dp{}, dw{};
        bool made = false;
        for (const Var& v : vars) {
          if (v.kind == VarKind::Tunable || (v.kind == VarKind::Uncertainty) != uncertainty) continue;
          if (!made) {
            made = true;
            if (rec.rotation) {
              Sym d[3];
              for (int r = 0; r < 3; ++r) d[r] = sum({term(1, B.p[r]), term(-1, rec.o[r])});
              dp = cross(rec.w, d);
              for (int r = 0; r < 3; ++r) dw[r] = rec.w[r];
            } else {
              for (int r = 0; r < 3; ++r) dp[r] = rec.w[r], dw[r] = Sym::k(0);
            }
          }
          const ExprPtr c = derivative(rec.amount, v);
          const double k = c->is_num() ? c->value : 1.0;
          const int i = static_cast<int>(sh.scols.size());
          sh.scols.push_back({v, c->is_num() ? nullptr : c, i});
          for (int r = 0; r < 3; ++r)
            o << "  sh.sc[" << i << "][" << 2 * r << "] = " << sum_text({term(k, dp[r])}) << ";\n"
              << "  sh.sc[" << i << "][" << 2 * r + 1 << "] = " << sum_text({term(k, dw[r])}) << ";\n";
        }
      }
      if (!uncertainty) sh.n_sq = static_cast<int>(sh.scols.size());
    };
    o << "  // Their columns: the prefix's axes and moments, the suffix's twists.\n";
    columns(false);
    o << "  if (!with_u) return;\n";
    columns(true);
    return sh;
  }

  enum class Mode { Value, Jacobian };

  std::string loop_signature(size_t li, Mode mode) const {
    std::ostringstream o;
    o << (mode == Mode::Value ? "void loop_" + identifier(s_.loops[li].name) + "_value"
                              : "void loop_" + identifier(s_.loops[li].name) + "_jacobian")
      << "(" << args_decl() << ",\n    [[maybe_unused]] const Shared& sh, double* l";
    if (mode == Mode::Jacobian)
      o << ", [[maybe_unused]] double* Lf, [[maybe_unused]] double* Lq,\n    [[maybe_unused]] double* Lu, "
           "[[maybe_unused]] int what";
    o << ")";
    return o.str();
  }

  /// One loop: T = A (shared) * middle (walked here) * B (shared), l = (p, rpy) of T; in
  /// Jacobian mode also its columns: L_f into Lf always, L_q when J, L_u when J and with_u.
  void emit_loop(std::ostringstream& out, size_t li, Mode mode) {
    std::ostringstream body;
    emit_loop_body(body, li, mode);
    out << prune(body.str());
  }
  void emit_loop_body(std::ostringstream& o, size_t li, Mode mode) {
    const Loop& loop = s_.loops[li];
    out_ = &o;
    o << "// Loop '" << loop.name << "' (" << loop.where.str() << "), rows " << loop.row << ".."
      << loop.row + 5 << ":\n";
    for (const auto& st : loop.steps) o << "//   " << comment(st) << "\n";
    o << loop_signature(li, mode) << " {\n";
    const Chain& ch = loop.chain;
    const size_t mid_end = ch.size() - ns_;
    SPose T = shared_.A;
    std::vector<Record> mid;
    walk(T, ch, np_, mid_end, mode == Mode::Jacobian ? &mid : nullptr);
    SPose F;
    if (ns_) {
      o << "  // * the shared suffix\n";
      compose_into(F, T, shared_.B, *this);
    } else {
      F = T;
    }
    const int row = loop.row;
    auto write = [&](const std::string& target, const Sym& v) {
      o << indent_ << target << " = " << sym_text(v) << ";\n";
    };
    for (int r = 0; r < 3; ++r) write("l[" + std::to_string(row + r) + "]", F.p[r]);
    const Sym h = sum({term(1, F.R[0][0], F.R[0][0]), term(1, F.R[1][0], F.R[1][0])});
    const Sym hs = h.known ? Sym::k(std::sqrt(h.c)) : named("std::sqrt(" + h.n + ")");
    o << "  l[" << row + 3 << "] = std::atan2(" << sym_text(F.R[2][1]) << ", " << sym_text(F.R[2][2])
      << ");\n"
      << "  l[" << row + 4 << "] = std::atan2(-(" << sym_text(F.R[2][0]) << "), " << sym_text(hs) << ");\n"
      << "  l[" << row + 5 << "] = std::atan2(" << sym_text(F.R[1][0]) << ", " << sym_text(F.R[0][0])
      << ");\n";
    if (mode == Mode::Value) {
      o << "}\n\n";
      return;
    }
    // The rpy rate map of tasc::RpyRateMap from R itself: cos(theta) = h / n, sin(theta) =
    // -R20 / n (n = |R col 0| = 1 up to rounding), cos(psi) = R00 / h, sin(psi) = R10 / h.
    o << "  // Rate map (tasc::RpyRateMap) from R: w -> (phi', theta', psi').\n";
    const Sym n2 = sum({term(1, h), term(1, F.R[2][0], F.R[2][0])});
    const Sym n = n2.known ? Sym::k(std::sqrt(n2.c)) : named("std::sqrt(" + n2.n + ")");
    const Sym ih = named("1.0 / " + sym_text(hs));
    const Sym cpsi = named(sym_text(hs) + " > 0 ? " + sym_text(F.R[0][0]) + " * " + ih.n + " : 1.0");
    const Sym spsi = named(sym_text(hs) + " > 0 ? " + sym_text(F.R[1][0]) + " * " + ih.n + " : 0.0");
    const Sym ict = named(sym_text(n) + " * " + ih.n);
    const Sym sth = named("-(" + sym_text(F.R[2][0]) + ") / " + sym_text(n));
    const Sym a = sum({term(1, cpsi, ict)}), b = sum({term(1, spsi, ict)});
    auto rate = [&](const Sym w[3]) -> std::array<Sym, 3> {
      const Sym r0 = sum({term(1, a, w[0]), term(1, b, w[1])});
      return {r0, sum({term(1, cpsi, w[1]), term(-1, spsi, w[0])}), sum({term(1, w[2]), term(1, sth, r0)})};
    };
    // G = rate map * R of (prefix * middle): the suffix's dw columns map straight to rpy rates.
    Sym G[3][3];
    bool have_g = false;
    auto make_g = [&]() {
      if (have_g) return;
      have_g = true;
      for (int c = 0; c < 3; ++c) {
        const Sym col[3] = {T.R[0][c], T.R[1][c], T.R[2][c]};
        const auto g = rate(col);
        for (int r = 0; r < 3; ++r) G[r][c] = g[r];
      }
    };
    // Contributions per coordinate: which records, with which coefficient.
    struct Contribution {
      int segment;  // 0 prefix, 1 middle, 2 suffix
      const Record* rec;
      ExprPtr coef;
      int index = -1;  // suffix: the column in sh.sc
    };
    std::map<Var, std::vector<Contribution>> by_var;
    auto collect = [&](int segment, const std::vector<Record>& recs) {
      for (const Record& rec : recs) {
        std::set<Var> vars;
        collect_vars(rec.amount, vars);
        for (const Var& v : vars)
          if (v.kind != VarKind::Tunable) by_var[v].push_back({segment, &rec, derivative(rec.amount, v)});
      }
    };
    collect(0, shared_.pre);
    collect(1, mid);
    for (const auto& sc : shared_.scols)
      by_var[sc.v].push_back({2, nullptr, sc.coef ? sc.coef : num(1), sc.index});
    // The suffix's columns mapped into this loop, one loop over the columns that the compiler
    // vectorizes: mp = R (prefix * middle) sdp, mr = G sdw (G = rate map * R).
    bool suffix_declared = false, suffix_mapped[2] = {false, false};
    auto map_suffix = [&](bool uncertainty) {
      if (suffix_mapped[uncertainty]) return;
      suffix_mapped[uncertainty] = true;
      make_g();
      const size_t n = shared_.scols.size();
      if (!suffix_declared) o << "  double mp[3][" << n << "], mr[3][" << n << "];\n";
      suffix_declared = true;
      o << "  for (int c = " << (uncertainty ? shared_.n_sq : 0) << "; c < "
        << (uncertainty ? n : static_cast<size_t>(shared_.n_sq)) << "; ++c) {\n";
      for (int r = 0; r < 3; ++r) {
        std::vector<Term> tp, tr;
        for (int i = 0; i < 3; ++i) {
          tp.push_back(term(1, T.R[r][i], Sym::v("sh.sc[c][" + std::to_string(2 * i) + "]")));
          tr.push_back(term(1, G[r][i], Sym::v("sh.sc[c][" + std::to_string(2 * i + 1) + "]")));
        }
        o << "    mp[" << r << "][c] = " << sum_text(tp) << ";\n    mr[" << r << "][c] = " << sum_text(tr)
          << ";\n";
      }
      o << "  }\n";
    };
    const int feature_offset = s_.groups[1][loop.feature_group].offset;
    auto column = [&](const Var& v, const std::vector<Contribution>& list) {
      std::vector<Term> dp[3], dw[3], rr[3];
      for (const Contribution& c : list) {
        Sym coef = Sym::k(1);
        if (!c.coef->is_num()) {
          const std::string e = code(c.coef, indent_.c_str());
          flush(o);
          coef = named(e);
        } else {
          coef = Sym::k(c.coef->value);
        }
        if (c.segment == 2) {
          map_suffix(v.kind == VarKind::Uncertainty);
          const std::string i = std::to_string(c.index);
          for (int r = 0; r < 3; ++r) {
            dp[r].push_back(term(1, coef, Sym::v("mp[" + std::to_string(r) + "][" + i + "]")));
            rr[r].push_back(term(1, coef, Sym::v("mr[" + std::to_string(r) + "][" + i + "]")));
          }
          continue;
        }
        const Record& rec = *c.rec;
        if (!rec.rotation) {
          for (int r = 0; r < 3; ++r) dp[r].push_back(term(1, coef, rec.w[r]));
          continue;
        }
        std::array<Sym, 3> x;
        if (c.segment == 0) {  // w x p + (o x w)
          x = {sum({term(1, rec.w[1], F.p[2]), term(-1, rec.w[2], F.p[1]), term(1, rec.o[0])}),
               sum({term(1, rec.w[2], F.p[0]), term(-1, rec.w[0], F.p[2]), term(1, rec.o[1])}),
               sum({term(1, rec.w[0], F.p[1]), term(-1, rec.w[1], F.p[0]), term(1, rec.o[2])})};
        } else {  // w x (p - o)
          Sym d[3];
          for (int r = 0; r < 3; ++r) d[r] = sum({term(1, F.p[r]), term(-1, rec.o[r])});
          x = cross(rec.w, d);
        }
        for (int r = 0; r < 3; ++r)
          dp[r].push_back(term(1, coef, x[r])), dw[r].push_back(term(1, coef, rec.w[r]));
      }
      Sym w[3], p[3];
      for (int r = 0; r < 3; ++r) w[r] = sum(dw[r]), p[r] = sum(dp[r]);
      const auto rates = rate(w);
      Sym rpy[3];
      for (int r = 0; r < 3; ++r) {
        rr[r].push_back(term(1, rates[r]));
        rpy[r] = sum(rr[r]);
      }
      std::string target;
      int col = v.index, r0 = row;
      int ld = 6 * static_cast<int>(s_.loops.size());  // rows of L_q and L_u (column-major)
      if (v.kind == VarKind::Robot) target = "Lq";
      if (v.kind == VarKind::Uncertainty) target = "Lu";
      if (v.kind == VarKind::Feature) target = "Lf", col = v.index - feature_offset, r0 = 0, ld = 6;
      o << indent_ << "// d l / d " << s_.var_name(v) << "\n";
      for (int r = 0; r < 6; ++r) {
        const Sym& x = r < 3 ? p[r] : rpy[r - 3];
        // Every row of a column the chain touches is written, also a zero known at generation:
        // callers may reuse the containers (the kernel transforms them in place).
        write(target + "[" + std::to_string(col * ld + r0 + r) + "]", x);
      }
    };
    o << "  // Columns: each elementary E_k(s) after prefix P_k adds the spatial twist of its axis:\n"
      << "  // rotation -> dw = c w_k, dp = c w_k x (p - o_k); translation -> dp = c d_k.\n";
    for (const auto& [v, list] : by_var)
      if (v.kind == VarKind::Feature) column(v, list);
    // A coordinate whose one contribution is a suffix column with a number as factor (folded
    // into the column): its six rows are R dp and G dw straight into J, one loop over them
    // (pairs of adjacent rows, which the compiler can vectorize).
    auto direct_suffix = [](const std::vector<Contribution>& list) {
      return list.size() == 1 && list[0].segment == 2 && list[0].coef->is_num(1);
    };
    auto suffix_loop = [&](VarKind kind) {
      std::string sc, col;
      for (const auto& [v, list] : by_var)
        if (v.kind == kind && direct_suffix(list)) {
          sc += (sc.empty() ? "" : ", ") + std::to_string(list[0].index);
          col += (col.empty() ? "" : ", ") + std::to_string(v.index);
        }
      if (sc.empty()) return;
      make_g();
      const std::string m = kind == VarKind::Robot ? "Lq" : "Lu";
      o << "  {  // the suffix's columns of " << (kind == VarKind::Robot ? "chi_q" : "chi_u") << "\n"
        << "    static constexpr int sc[] = {" << sc << "}, col[] = {" << col << "};\n"
        << "    for (int k = 0; k < " << std::count(sc.begin(), sc.end(), ',') + 1 << "; ++k) {\n"
        << "      const double* a = sh.sc[sc[k]];\n"
        << "      double* out = " << m << " + col[k] * " << 6 * s_.loops.size() << " + " << row << ";\n";
      for (int r = 0; r < 6; ++r) {
        std::vector<Term> t;
        for (int i = 0; i < 3; ++i)
          t.push_back(r < 3 ? term(1, T.R[r][i], Sym::v("a[" + std::to_string(2 * i) + "]"))
                            : term(1, G[r - 3][i], Sym::v("a[" + std::to_string(2 * i + 1) + "]")));
        o << "      out[" << r << "] = " << sum_text(t) << ";\n";
      }
      o << "    }\n  }\n";
    };
    o << "  if (what < 1) return;  // L_f only\n";
    suffix_loop(VarKind::Robot);
    for (const auto& [v, list] : by_var)
      if (v.kind == VarKind::Robot && !direct_suffix(list)) column(v, list);
    o << "  if (what < 2) return;  // no L_u\n";
    suffix_loop(VarKind::Uncertainty);
    for (const auto& [v, list] : by_var)
      if (v.kind == VarKind::Uncertainty && !direct_suffix(list)) column(v, list);
    o << "}\n\n";
  }

  // Direct feature resolution (the seed's compute_feat_coord): F(chi_f) = inv(pre) inv(post).
  struct Direct {
    bool ok = false;
    std::string why;
    size_t first = 0, last = 0;
    size_t r1 = 0, r3 = 0;            // the rpy triple inside the segment
    bool inverted = false;            // Rx(-roll) Ry(-pitch) Rz(-yaw) instead of Rz Ry Rx
    int angle_var[3] = {-1, -1, -1};  // roll, pitch, yaw feature indices
  };

  static bool single_var(const ExprPtr& e, Var& v, int& sign) {
    if (e->op == Expr::Op::Var) {
      v = e->var;
      sign = 1;
      return true;
    }
    if (e->op == Expr::Op::Neg && e->args[0]->op == Expr::Op::Var) {
      v = e->args[0]->var;
      sign = -1;
      return true;
    }
    return false;
  }

  Direct analyse_direct(const Loop& loop) const {
    Direct d;
    const Chain& ch = loop.chain;
    auto feature_op = [&](const Elementary& e) {
      if (!e.amount) return false;
      std::set<Var> vars;
      collect_vars(e.amount, vars);
      for (const Var& v : vars)
        if (v.kind == VarKind::Feature) return true;
      return false;
    };
    bool any = false;
    for (size_t k = 0; k < ch.size(); ++k)
      if (feature_op(ch[k])) {
        if (!any) d.first = k;
        d.last = k;
        any = true;
      }
    if (!any) return d;
    std::vector<size_t> rot_ops;  // rotation-carrying ops of the segment
    std::vector<size_t> feature_rots;
    for (size_t k = d.first; k <= d.last; ++k) {
      const Elementary& e = ch[k];
      if (e.amount && depends_on_coordinates(e.amount) && !feature_op(e)) {
        d.why = "robot or uncertainty coordinates inside the feature segment";
        return d;
      }
      if (feature_op(e)) {
        Var v{};
        int sign = 0;
        if (!single_var(e.amount, v, sign)) {
          d.why = "feature coordinate enters non-linearly";
          return d;
        }
      }
      bool carries_rotation =
          e.kind == Kind::Rotation || (e.kind == Kind::Constant && !e.constant.R.isIdentity(1e-15));
      if (carries_rotation) rot_ops.push_back(k);
      if (e.kind == Kind::Rotation && feature_op(e)) feature_rots.push_back(k);
    }
    if (feature_rots.size() != 3) {
      d.why = "not three feature rotations";
      return d;
    }
    auto pos = [&](size_t k) { return std::find(rot_ops.begin(), rot_ops.end(), k) - rot_ops.begin(); };
    if (pos(feature_rots[1]) != pos(feature_rots[0]) + 1 ||
        pos(feature_rots[2]) != pos(feature_rots[1]) + 1) {
      d.why = "feature rotations are not consecutive";
      return d;
    }
    int axes[3] = {0, 0, 0}, signs[3] = {0, 0, 0};
    Var vars[3] = {{VarKind::Feature, -1}, {VarKind::Feature, -1}, {VarKind::Feature, -1}};
    for (int i = 0; i < 3; ++i) {
      axes[i] = ch[feature_rots[i]].axis;
      single_var(ch[feature_rots[i]].amount, vars[i], signs[i]);
    }
    if (axes[0] == 2 && axes[1] == 1 && axes[2] == 0 && signs[0] == 1 && signs[1] == 1 && signs[2] == 1) {
      d.angle_var[2] = vars[0].index, d.angle_var[1] = vars[1].index, d.angle_var[0] = vars[2].index;
    } else if (axes[0] == 0 && axes[1] == 1 && axes[2] == 2 && signs[0] == -1 && signs[1] == -1 &&
               signs[2] == -1) {
      d.inverted = true;
      d.angle_var[0] = vars[0].index, d.angle_var[1] = vars[1].index, d.angle_var[2] = vars[2].index;
    } else {
      d.why = "feature rotations are not an rpy triple";
      return d;
    }
    d.r1 = feature_rots[0];
    d.r3 = feature_rots[2];
    int translations = 0;
    for (size_t k = d.first; k <= d.last; ++k)
      if (ch[k].kind == Kind::Translation && feature_op(ch[k])) ++translations;
    if (translations != 3) {
      d.why = "not three feature translations";
      return d;
    }
    d.ok = true;
    return d;
  }

  std::string direct_signature(size_t li) const {
    return "bool loop_" + identifier(s_.loops[li].name) +
           "_direct([[maybe_unused]] const double* P, [[maybe_unused]] const double* q,\n"
           "    [[maybe_unused]] const double* u, double* f)";
  }
  /// Symbolic 3x3 products for features_direct: X^T (tx) or X, times Y^T (ty) or Y.
  void mat3(Sym out[3][3], const Sym X[3][3], bool tx, const Sym Y[3][3], bool ty) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        std::vector<Term> t;
        for (int k = 0; k < 3; ++k) t.push_back(term(1, tx ? X[k][r] : X[r][k], ty ? Y[c][k] : Y[k][c]));
        out[r][c] = sum(t);
      }
  }
  SPose inverse(const SPose& T) {
    SPose I;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) I.R[r][c] = T.R[c][r];
    for (int r = 0; r < 3; ++r)
      I.p[r] = sum({term(-1, I.R[r][0], T.p[0]), term(-1, I.R[r][1], T.p[1]), term(-1, I.R[r][2], T.p[2])});
    return I;
  }

  /// Direct feature resolution (see analyse_direct), straight-line like the loops.
  void emit_direct(std::ostringstream& out, size_t li, const Direct& d) {
    const Loop& loop = s_.loops[li];
    const Chain& ch = loop.chain;
    std::ostringstream o;
    out_ = &o;
    o << "// Loop '" << loop.name << "': chi_f directly from the true chain (no iteration).\n"
      << direct_signature(li) << " {\n";
    SPose pre, post, A, B;
    walk(pre, ch, 0, d.first, nullptr);
    walk(post, ch, d.last + 1, ch.size(), nullptr);
    o << "  // M = inv(pre) inv(post) = F(chi_f)\n";
    SPose M;
    compose_into(M, inverse(pre), inverse(post), *this);
    o << "  // A, B: the rotations around the rpy triple\n";
    for (size_t k = d.first; k < d.r1; ++k)
      if (ch[k].kind != Kind::Translation) walk(A, ch, k, k + 1, nullptr);
    for (size_t k = d.r3 + 1; k <= d.last; ++k)
      if (ch[k].kind != Kind::Translation) walk(B, ch, k, k + 1, nullptr);
    Sym AM[3][3], R[3][3];
    mat3(AM, A.R, true, M.R, false);  // A^T M.R
    mat3(R, AM, false, B.R, true);    // A^T M.R B^T
    if (d.inverted) {
      Sym T[3][3];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) T[r][c] = R[c][r];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R[r][c] = T[r][c];
    }
    const Sym h2 = sum({term(1, R[0][0], R[0][0]), term(1, R[1][0], R[1][0])});
    const Sym a[3] = {named("std::atan2(" + sym_text(R[2][1]) + ", " + sym_text(R[2][2]) + ")"),
                      named("std::atan2(-(" + sym_text(R[2][0]) + "), std::sqrt(" + sym_text(h2) + "))"),
                      named("std::atan2(" + sym_text(R[1][0]) + ", " + sym_text(R[0][0]) + ")")};
    for (int i = 0; i < 3; ++i) o << "  f[" << d.angle_var[i] << "] = " << a[i].n << ";\n";
    o << "  // Translations are linear once the angles are known: M.p = c + A3 * t.\n";
    SPose S;
    Sym c[3] = {Sym::k(0), Sym::k(0), Sym::k(0)}, A3[3][3];
    std::vector<int> tvars;
    for (size_t k = d.first; k <= d.last; ++k) {
      const Elementary& e = ch[k];
      Var v{};
      int sign = 0;
      const bool feature_translation =
          e.kind == Kind::Translation && single_var(e.amount, v, sign) && v.kind == VarKind::Feature;
      if (feature_translation) {
        const int col = static_cast<int>(tvars.size());
        tvars.push_back(v.index);
        for (int r = 0; r < 3; ++r) A3[r][col] = sum({term(sign, S.R[r][e.axis])});
      } else if (e.kind == Kind::Translation) {
        auto [x, xs] = amount(e.amount);
        for (int r = 0; r < 3; ++r) c[r] = sum({term(1, c[r]), term(xs, S.R[r][e.axis], x)});
      } else {
        walk(S, ch, k, k + 1, nullptr);
        if (e.kind == Kind::Constant)
          for (int r = 0; r < 3; ++r) c[r] = sum({term(1, c[r]), term(1, S.p[r])}), S.p[r] = Sym::k(0);
      }
    }
    // t = A3^-1 (M.p - c) by Cramer's rule: the rows of A3^-1 are the columns' cross
    // products over det.
    const Sym c0[3] = {A3[0][0], A3[1][0], A3[2][0]}, c1[3] = {A3[0][1], A3[1][1], A3[2][1]},
              c2[3] = {A3[0][2], A3[1][2], A3[2][2]};
    const auto x12 = cross(c1, c2), x20 = cross(c2, c0), x01 = cross(c0, c1);
    const Sym det = sum({term(1, c0[0], x12[0]), term(1, c0[1], x12[1]), term(1, c0[2], x12[2])});
    o << "  if (!(std::abs(" << sym_text(det) << ") > 1e-12)) return false;  // degenerate here\n";
    Sym b[3];
    for (int r = 0; r < 3; ++r) b[r] = sum({term(1, M.p[r]), term(-1, c[r])});
    const std::array<Sym, 3>* rows[3] = {&x12, &x20, &x01};
    std::string finite;
    for (size_t i = 0; i < tvars.size(); ++i) {
      const auto& x = *rows[i];
      const Sym dot = sum({term(1, x[0], b[0]), term(1, x[1], b[1]), term(1, x[2], b[2])});
      const Sym t = named(sym_text(dot) + " / " + sym_text(det));
      o << "  f[" << tvars[i] << "] = " << t.n << ";\n";
      finite += (finite.empty() ? "" : " + ") + t.n;
    }
    o << "  return std::isfinite(" << (finite.empty() ? "0.0" : finite) << ") && std::isfinite(" << a[0].n
      << " + " << a[1].n << " + " << a[2].n << ");\n}\n\n";
    out << prune(o.str());
  }

  void emit_equations(std::ostringstream& o, const std::vector<OutputEquation>& eqs, const char* fn,
                      const char* jac_fn, const char* vec_type, const char* vec, const char* jac_type,
                      const char* jac) {
    o << "void Task::" << fn << "([[maybe_unused]] const VectorP& P, [[maybe_unused]] const VectorQ& q,\n"
      << "    [[maybe_unused]] const VectorF& f, [[maybe_unused]] " << vec_type << "& " << vec << ") {\n";
    for (size_t i = 0; i < eqs.size(); ++i) {
      const std::string value = code(eqs[i].expr);
      flush(o);
      o << "  " << vec << "[" << i << "] = " << value << ";  // "
        << comment(eqs[i].name + " = " + eqs[i].text + "  (" + eqs[i].where.str() + ")") << "\n";
    }
    o << "}\n\n";
    o << "void Task::" << jac_fn << "(const VectorP& P, const VectorQ& q, const VectorF& f, " << vec_type
      << "& " << vec << ",\n    [[maybe_unused]] " << jac_type << "& " << jac << ") {\n"
      << "  " << fn << "(P, q, f, " << vec << ");\n";
    for (size_t i = 0; i < eqs.size(); ++i) {
      std::set<Var> vars;
      collect_vars(eqs[i].expr, vars);
      for (const Var& v : vars) {
        if (v.kind == VarKind::Tunable) continue;
        const char* block = v.kind == VarKind::Robot ? ".dq" : ".df";
        const std::string value = code(derivative(eqs[i].expr, v));
        flush(o);
        o << "  " << jac << block << "(" << i << ", " << v.index << ") = " << value << ";  // d "
          << eqs[i].name << " / d " << s_.var_name(v) << "\n";
      }
    }
    o << "}\n\n";
  }

  std::string banner(const std::string& what) const {
    return "// Generated by tasc-taskc from " + comment(s_.source_file) + ": " + what +
           ".\n// Do not edit: edit the task file; the build regenerates this file when it changes.\n";
  }
  /// The internal functions take the vectors' data (no Eigen in their translation units).
  static std::string args_decl() {
    return "[[maybe_unused]] const double* P, [[maybe_unused]] const double* q,\n"
           "    [[maybe_unused]] const double* f, [[maybe_unused]] const double* u";
  }

  /// The loops of part `k` of kParts (loop i is in part i % kParts).
  std::vector<size_t> loops_of_part(int k) const {
    std::vector<size_t> v;
    for (size_t li = 0; li < s_.loops.size(); ++li)
      if (static_cast<int>(li % kParts) == k) v.push_back(li);
    return v;
  }

  void sources(GeneratedCode& out) {
    find_shared();
    const std::string ns = "tasc::tasks::" + s_.name;
    // Shared sub-chains: generated once for the Jacobians (which fixes the slots), once for
    // the values (the same pose slots first).
    std::ostringstream shared_j, shared_v;
    shared_ = emit_shared(shared_j, true);
    emit_shared(shared_v, false);

    // The internal header: the shared slots and the per-loop functions.
    std::ostringstream ih;
    ih << banner("the internal interface of its translation units")
       << "// Plain double arrays (the Eigen vectors' data, matrices column-major): the translation\n"
       << "// units of the loops and the shared sub-chains include no Eigen and compile fast.\n"
       << "#pragma once\n\nnamespace " << ns << "::detail {\n\n"
       << "/// What all loops share, evaluated once per call: the first " << np_
       << " elementaries of every loop (from the world)\n/// and the last " << ns_
       << " (to the world), their poses and, for the Jacobians, their columns.\n"
       << "struct Shared {\n  double v[" << std::max(1, shared_.slots) << "];\n"
       << "  double sc[" << std::max<size_t>(1, shared_.scols.size())
       << "][6];  // the suffix's columns\n};\n"
       << "void shared_values(" << args_decl() << ", Shared& sh);\n"
       << "void shared_jacobians(" << args_decl() << ", Shared& sh, bool with_u);\n\n";
    for (size_t li = 0; li < s_.loops.size(); ++li)
      ih << loop_signature(li, Mode::Value) << ";\n"
         << loop_signature(li, Mode::Jacobian) << ";\n"
         << direct_signature(li) << ";\n";
    ih << "\n}  // namespace " << ns << "::detail\n";
    out.files.push_back({s_.name + "_internal.hpp", ih.str()});

    // The shared sub-chains.
    std::ostringstream sc;
    sc << banner("the sub-chains all loops share") << "#include \"" << s_.name
       << "_internal.hpp\"\n\n#include <cmath>\n\nnamespace " << ns << "::detail {\n\n"
       << "void shared_values(" << args_decl() << ", [[maybe_unused]] Shared& sh) {\n"
       << prune(shared_v.str()) << "}\n\n"
       << "void shared_jacobians(" << args_decl() << ", [[maybe_unused]] Shared& sh,\n"
       << "    [[maybe_unused]] bool with_u) {\n"
       << prune(shared_j.str()) << "}\n\n}  // namespace " << ns << "::detail\n";
    out.files.push_back({s_.name + "_shared.cpp", sc.str()});

    // Direct feature resolution.
    std::ostringstream dr;
    dr << banner("direct feature resolution") << "#include \"" << s_.name
       << "_internal.hpp\"\n\n#include <cmath>\n\nnamespace " << ns << "::detail {\n\n";
    std::vector<Direct> direct;
    for (size_t li = 0; li < s_.loops.size(); ++li) {
      direct.push_back(analyse_direct(s_.loops[li]));
      if (direct.back().ok)
        emit_direct(dr, li, direct.back());
      else
        dr << "// Loop '" << s_.loops[li].name << "' has no direct solution: " << direct.back().why
           << ".\n\n";
    }
    dr << "}  // namespace " << ns << "::detail\n";
    out.files.push_back({s_.name + "_direct.cpp", dr.str()});

    // The kinematics: the public loop functions and features_direct, calling the above.
    std::ostringstream k;
    k << banner("loop entry points") << "#include \"" << s_.name << ".hpp\"\n\n#include \"" << s_.name
      << "_internal.hpp\"\n\nnamespace " << ns << " {\n\n";
    auto each_loop = [&](const char* what) {
      std::string body;
      for (size_t li = 0; li < s_.loops.size(); ++li) {
        const std::string id = identifier(s_.loops[li].name), i = std::to_string(li);
        const std::string x = "P.data(), q.data(), f.data(), u.data(), sh, l.data()";
        if (std::string(what) == "value")
          body += "  detail::loop_" + id + "_value(" + x + ");\n";
        else if (std::string(what) == "full")
          body += "  detail::loop_" + id + "_jacobian(" + x + ", J.Lf[" + i +
                  "].data(), J.Lq.data(), J.Lu.data(), 2);\n";
        else if (std::string(what) == "qf")
          body += "  detail::loop_" + id + "_jacobian(" + x + ", J.Lf[" + i +
                  "].data(), J.Lq.data(), nullptr, 1);\n";
        else
          body +=
              "  detail::loop_" + id + "_jacobian(" + x + ", Lf[" + i + "].data(), nullptr, nullptr, 0);\n";
      }
      return body;
    };
    k << "void Task::loop_constraints(const VectorP& P, const VectorQ& q, const VectorF& f, const VectorU& "
         "u,\n"
      << "                            VectorL& l) {\n  detail::Shared sh;\n  detail::shared_values(P.data(), "
         "q.data(), f.data(), u.data(), sh);\n"
      << each_loop("value") << "}\n\n"
      << "void Task::loop_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f, const VectorU& u,\n"
      << "                          VectorL& l, LoopJacobians& J) {\n  detail::Shared sh;\n"
      << "  detail::shared_jacobians(P.data(), q.data(), f.data(), u.data(), sh, true);\n"
      << each_loop("full") << "}\n\n"
      << "void Task::loop_jacobians_qf(const VectorP& P, const VectorQ& q, const VectorF& f, const VectorU& "
         "u,\n"
      << "                             VectorL& l, LoopJacobians& J) {\n  detail::Shared sh;\n"
      << "  detail::shared_jacobians(P.data(), q.data(), f.data(), u.data(), sh, false);\n"
      << each_loop("qf") << "}\n\n"
      << "void Task::feature_jacobians(const VectorP& P, const VectorQ& q, const VectorF& f, const VectorU& "
         "u,\n"
      << "                             VectorL& l, FeatureBlocks& Lf) {\n  detail::Shared sh;\n"
      << "  detail::shared_values(P.data(), q.data(), f.data(), u.data(), sh);\n"
      << each_loop("feature") << "}\n\n";
    k << "bool Task::features_direct([[maybe_unused]] const VectorP& P, [[maybe_unused]] const VectorQ& q,\n"
      << "                           [[maybe_unused]] const VectorU& u, [[maybe_unused]] VectorF& f) {\n"
      << "  bool ok = true;\n";
    for (size_t li = 0; li < s_.loops.size(); ++li) {
      if (direct[li].ok)
        k << "  ok = detail::loop_" << identifier(s_.loops[li].name)
          << "_direct(P.data(), q.data(), u.data(), f.data()) && ok;\n";
      else
        k << "  ok = false;  // loop '" << s_.loops[li].name << "': " << direct[li].why << "\n";
    }
    k << "  return ok;\n}\n\n}  // namespace " << ns << "\n";
    out.files.push_back({s_.name + "_kinematics.cpp", k.str()});

    // The loops, split into kParts translation units (compiled in parallel).
    for (int part = 0; part < kParts; ++part) {
      std::ostringstream p;
      p << banner("loops, part " + std::to_string(part) + " of " + std::to_string(kParts));
      const auto loops = loops_of_part(part);
      if (loops.empty()) {
        p << "// (no loop in this part)\n";
      } else {
        p << "#include \"" << s_.name << "_internal.hpp\"\n\n#include <cmath>\n\n"
          << "namespace " << ns << "::detail {\n\n";
        for (size_t li : loops) {
          emit_loop(p, li, Mode::Value);
          emit_loop(p, li, Mode::Jacobian);
        }
        p << "}  // namespace " << ns << "::detail\n";
      }
      out.files.push_back({s_.name + "_loops_" + std::to_string(part) + ".cpp", p.str()});
    }

    // Output and measurement equations.
    std::ostringstream o;
    o << banner("output and measurement equations") << "#include \"" << s_.name
      << ".hpp\"\n\n#include <cmath>\n\nnamespace " << ns << " {\n\n";
    emit_equations(o, s_.outputs, "outputs", "output_jacobians", "VectorY", "y", "OutputJacobians", "F");
    emit_equations(o, s_.measurements, "measurements", "measurement_jacobians", "VectorZ", "z",
                   "MeasurementJacobians", "H");

    o << "void Task::measurement_domain([[maybe_unused]] const VectorP& P, [[maybe_unused]] const VectorQ& "
         "q,\n"
      << "    [[maybe_unused]] const VectorF& f, [[maybe_unused]] std::array<bool, nz>& inside) {\n";
    for (size_t i = 0; i < s_.measurements.size(); ++i) {
      std::string cond;
      for (const auto& b : s_.measurements[i].domain) {
        std::string e = "(" + code(b.expr) + ")";
        if (b.min > -1e299) cond += std::string(cond.empty() ? "" : " && ") + e + " >= " + lit(b.min);
        if (b.max < 1e299) cond += std::string(cond.empty() ? "" : " && ") + e + " <= " + lit(b.max);
      }
      flush(o);
      o << "  inside[" << i << "] = " << (cond.empty() ? "true" : cond) << ";  // " << s_.measurements[i].name
        << "\n";
    }
    o << "}\n\n";

    o << "}  // namespace " << ns << "\n";
    out.files.push_back({s_.name + "_equations.cpp", o.str()});

    // Parameters and metadata (what a nominal value or a range changes).
    o.str("");
    o << banner("parameters and metadata") << "#include \"" << s_.name << ".hpp\"\n\nnamespace " << ns
      << " {\n\n";
    o << "Task::VectorP Task::default_parameters() {\n  VectorP P;\n";
    for (const auto& p : s_.parameters)
      if (p.tunable) o << "  P[" << p.index << "] = " << lit(p.value) << ";  // " << p.name << "\n";
    o << "  return P;\n}\n\n";
    o << "namespace {\n\n";
    const char* kinds[3] = {"robot", "feature", "uncertainty"};
    for (int k = 0; k < 3; ++k) {
      if (s_.coords[k].empty()) continue;
      o << "const tasc::CoordinateInfo k_" << kinds[k] << "[] = {\n";
      for (const auto& c : s_.coords[k])
        o << "    {" << quote(c.name) << ", " << quote(s_.groups[k][c.group].name) << ", " << lit(c.nominal)
          << ", " << lit(c.min) << ", " << lit(c.max) << "},\n";
      o << "};\nconst tasc::CoordinateGroupInfo k_" << kinds[k] << "_groups[] = {\n";
      for (const auto& g : s_.groups[k])
        o << "    {" << quote(g.name) << ", " << g.offset << ", " << g.size() << "},\n";
      o << "};\n";
    }
    if (!s_.parameters.empty()) {
      o << "const tasc::ParameterInfo k_parameters[] = {\n";
      for (const auto& p : s_.parameters)
        o << "    {" << quote(p.name) << ", " << lit(p.value) << ", " << (p.tunable ? "true" : "false")
          << ", " << p.index << ", " << quote(p.unit) << ", " << lit(p.min) << ", " << lit(p.max) << "},\n";
      o << "};\n";
    }
    o << "const tasc::LoopInfo k_loops[] = {\n";
    for (size_t li = 0; li < s_.loops.size(); ++li) {
      const Loop& l = s_.loops[li];
      std::string chain;
      for (const auto& st : l.steps) chain += st + "\n";
      o << "    {" << quote(l.name) << ", " << quote(s_.groups[1][l.feature_group].name) << ", " << l.row
        << ", " << s_.groups[1][l.feature_group].offset << ", " << (direct[li].ok ? "true" : "false")
        << ",\n     " << quote(chain) << "},\n";
    }
    o << "};\n";
    auto equations = [&](const char* var, const std::vector<OutputEquation>& eqs) {
      if (eqs.empty()) return;
      o << "const tasc::EquationInfo " << var << "[] = {\n";
      for (const auto& e : eqs)
        o << "    {" << quote(e.name) << ", " << quote(e.text) << ", " << quote(e.unit) << ", "
          << lit(e.tolerance) << "},\n";
      o << "};\n";
    };
    equations("k_outputs", s_.outputs);
    equations("k_measurements", s_.measurements);
    o << "\n}  // namespace\n\n";
    auto span = [&](bool present, const std::string& var) {
      return present ? "std::span(" + var + ")" : std::string("{}");
    };
    o << "const tasc::TaskInfo& Task::info() {\n  static const tasc::TaskInfo info{\n"
      << "      " << quote(s_.name) << ",\n      " << quote(s_.description) << ",\n      "
      << quote(s_.source_file) << ",\n";
    for (int k = 0; k < 3; ++k)
      o << "      " << span(!s_.coords[k].empty(), std::string("k_") + kinds[k]) << ",\n";
    for (int k = 0; k < 3; ++k)
      o << "      " << span(!s_.coords[k].empty(), std::string("k_") + kinds[k] + "_groups") << ",\n";
    o << "      " << span(!s_.parameters.empty(), "k_parameters") << ",\n"
      << "      std::span(k_loops),\n"
      << "      " << span(!s_.outputs.empty(), "k_outputs") << ",\n"
      << "      " << span(!s_.measurements.empty(), "k_measurements") << ",\n";
    const auto& dd = s_.drive;
    if (dd.present)
      o << "      {true, " << dd.x << ", " << dd.y << ", " << dd.psi << ", " << quote(dd.radius) << ", "
        << quote(dd.track) << "},\n";
    else
      o << "      {false, -1, -1, -1, \"\", \"\"},\n";
    o << "  };\n  return info;\n}\n\n}  // namespace tasc::tasks::" << s_.name << "\n";
    out.files.push_back({s_.name + ".cpp", o.str()});
  }

  static constexpr int kParts = 4;  // translation units of the loops (cmake/TascTask.cmake)
  const TaskSpec& s_;
  size_t np_ = 0, ns_ = 0;  // shared prefix and suffix lengths (find_shared)
  SharedSyms shared_;
  int next_scalar_ = 0;
  std::string pending_;  // temporaries of the expressions of the next statement
  int next_temporary_ = 0;
};

}  // namespace

GeneratedCode generate(const TaskSpec& spec) {
  return Generator(spec).run();
}

}  // namespace tasc::taskc
