// Task file -> TaskSpec: includes, template instantiation, name resolution, transform
// reduction to elementary chains, loop expansion and every validity check.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <unordered_map>

#include "task_spec.hpp"

namespace tasc::taskc {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// Chains

namespace {
/// Rotation about a coordinate axis; an angle within rounding of a multiple of pi/2 gives
/// exact 0 and +-1 (an axis permutation, no 6.12e-17 for cos(pi/2)), so that the products
/// of constants stay exact and the generated code can fold them.
Matrix3<double> exact_rotation(int axis, double angle) {
  double c = std::cos(angle), s = std::sin(angle);
  const double quarter = angle / (M_PI / 2), k = std::round(quarter);
  if (std::abs(quarter - k) <= 1e-14 * std::max(1.0, std::abs(quarter))) {
    const long m = static_cast<long>(std::fmod(k, 4.0) + 4) % 4;
    c = m == 0 ? 1 : m == 2 ? -1 : 0;
    s = m == 1 ? 1 : m == 3 ? -1 : 0;
  }
  Matrix3<double> R = Matrix3<double>::Identity();
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  R(i, i) = c, R(j, i) = s, R(i, j) = -s, R(j, j) = c;
  return R;
}
}  // namespace

Chain normalize(const Chain& chain) {
  Chain out;
  for (Elementary e : chain) {
    if (e.kind != Elementary::Kind::Constant && e.amount->is_num()) {
      Pose<double> c;
      if (e.kind == Elementary::Kind::Rotation)
        c.R = exact_rotation(e.axis, e.amount->value);
      else
        c.translate_axis(e.axis, e.amount->value);
      e.kind = Elementary::Kind::Constant;
      e.constant = c;
      e.amount = nullptr;
    }
    if (e.kind == Elementary::Kind::Constant && !out.empty() &&
        out.back().kind == Elementary::Kind::Constant) {
      out.back().constant = out.back().constant * e.constant;
      if (out.back().origin != e.origin) out.back().origin += " * " + e.origin;
    } else {
      out.push_back(e);
    }
    if (out.back().kind == Elementary::Kind::Constant && out.back().constant.R.isIdentity(1e-15) &&
        out.back().constant.p.isZero(1e-15))
      out.pop_back();
  }
  return out;
}

Chain inverse(const Chain& chain) {
  Chain out(chain.rbegin(), chain.rend());
  for (auto& e : out) {
    if (e.kind == Elementary::Kind::Constant)
      e.constant = e.constant.inverse();
    else
      e.amount = neg(e.amount);
    e.origin = "inv(" + e.origin + ")";
  }
  return out;
}

std::string TaskSpec::var_name(Var v) const {
  switch (v.kind) {
    case VarKind::Robot: return coords[0][v.index].name;
    case VarKind::Feature: return coords[1][v.index].name;
    case VarKind::Uncertainty: return coords[2][v.index].name;
    case VarKind::Tunable:
      for (const auto& p : parameters)
        if (p.tunable && p.index == v.index) return p.name;
  }
  return "?";
}

namespace {

/// One body (the task's own, or one template instance) to declare from.
struct Body {
  NodePtr node;
  std::string instance;  // "" for the task itself
};

class Loader {
 public:
  TaskSpec load(const std::string& path) {
    spec_.source_file = path;
    NodePtr root = load_document(path);
    spec_.dependencies.push_back(path);
    root->expect_keys(
        {"task", "description", "include", "use", "layout", "parameters", "coordinates", "nominal", "range",
         "objects", "joints", "loops", "outputs", "measurements", "platform"},
        "the task file");
    spec_.name = root->require("task", "the task file")->as_scalar("'task'");
    check_identifier(root->get("task"), spec_.name, "task name", false);
    if (auto d = root->get("description")) spec_.description = d->as_scalar("'description'");

    if (auto inc = root->get("include")) {
      inc->expect_sequence("'include'");
      for (const auto& f : inc->items) load_template_file(*f, fs::path(path).parent_path());
    }
    bodies_.push_back({root, ""});
    if (auto use = root->get("use")) {
      use->expect_sequence("'use'");
      for (const auto& u : use->items) instantiate(*u);
    }

    for (const auto& b : bodies_) declare_parameters(b);
    for (const auto& b : bodies_) declare_coordinates(b);
    apply_layout(root->get("layout"));
    for (const auto& b : bodies_) declare_frames(b);
    for (const auto& b : bodies_) declare_joints(b);
    resolve_frames();
    for (const auto& b : bodies_) declare_loops(b);
    for (const auto& b : bodies_) declare_outputs(b, "outputs", spec_.outputs, true);
    for (const auto& b : bodies_) declare_outputs(b, "measurements", spec_.measurements, false);
    order_outputs(root->get("layout"));
    for (const auto& b : bodies_) declare_nominal(b);
    // The task's own ranges come last and override a template's (the task knows its arm).
    for (const auto& b : bodies_)
      if (!b.instance.empty()) declare_range(b);
    declare_range(bodies_.front());
    check_nominal_in_range();
    for (const auto& b : bodies_) declare_platform(b);
    check_features();
    check_identifiers();
    return std::move(spec_);
  }

 private:
  // ----- names -------------------------------------------------------------------------
  static void check_identifier(const NodePtr& at, const std::string& name, const std::string& what,
                               bool dots) {
    bool ok = !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_');
    for (char c : name)
      ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || (dots && c == '.'));
    if (ok && dots) ok = name.back() != '.' && name.find("..") == std::string::npos;
    if (!ok)
      throw TaskError(at->where, "'" + name + "' is not a valid " + what + " (letters, digits, '_'" +
                                     (dots ? ", '.'" : "") + ")");
  }

  /// Expression names (coordinates, parameters) share one namespace, so do frames and
  /// joints (both appear in loops).
  void claim(std::map<std::string, SourceLocation>& space, const NodePtr& at, const std::string& name,
             const std::string& what) {
    check_identifier(at, name, what, true);
    auto [it, fresh] = space.emplace(name, at->where);
    if (!fresh)
      throw TaskError(at->where,
                      "duplicate name '" + name + "' (" + what + "); first declared at " + it->second.str());
  }

  // ----- templates ---------------------------------------------------------------------
  struct Template {
    NodePtr node;
    std::vector<std::string> argument_order;
    Arguments defaults;  // argument -> default (Null node: required)
  };

  void load_template_file(const Node& entry, const fs::path& dir) {
    const std::string& file = entry.as_scalar("an include entry");
    if (file.empty()) throw TaskError(entry.where, "an include entry names no file (\"\")");
    fs::path p = dir / file;
    std::error_code ec;
    if (!fs::exists(p, ec)) {
      if (ec && ec != std::errc::no_such_file_or_directory)
        throw TaskError(entry.where, "included file '" + excerpt(p.string()) + "': " + ec.message());
      throw TaskError(entry.where, "included file '" + p.string() + "' not found");
    }
    NodePtr t;
    try {
      t = load_document(p.string());
    } catch (const TaskError& e) {
      // Errors about the file itself (a directory, a device, too big) belong to the include
      // entry; errors inside it keep their own line.
      if (e.where().line > 0) throw;
      throw TaskError(entry.where, "included file '" + excerpt(p.string()) + "': " + e.message());
    }
    spec_.dependencies.push_back(p.string());
    t->expect_keys({"template", "description", "arguments", "parameters", "coordinates", "nominal", "range",
                    "objects", "joints", "loops", "outputs", "measurements", "platform"},
                   "a template file");
    std::string name = t->require("template", "a template file")->as_scalar("'template'");
    if (templates_.count(name))
      throw TaskError(t->get("template")->where, "duplicate template '" + name + "'");
    Template tpl{t, {}, {}};
    if (auto args = t->get("arguments")) {
      args->expect_map("'arguments'");
      for (const auto& [k, v] : args->entries) {
        if (k->scalar == "as") throw TaskError(k->where, "'as' is implicit and cannot be declared");
        tpl.argument_order.push_back(k->scalar);
        tpl.defaults[k->scalar] = v;
      }
    }
    templates_[name] = tpl;
  }

  void instantiate(const Node& use) {
    use.expect_keys({"template", "as", "with"}, "a 'use' entry");
    const std::string& name = use.require("template", "a 'use' entry")->as_scalar("'template'");
    NodePtr as = use.require("as", "a 'use' entry");
    check_identifier(as, as->as_scalar("'as'"), "instance name", true);
    auto it = templates_.find(name);
    if (it == templates_.end())
      throw TaskError(use.get("template")->where,
                      "unknown template '" + name + "' (is its file in 'include'?)");
    const Template& tpl = it->second;
    Arguments args;
    args["as"] = as;
    NodePtr with = use.get("with");
    if (with) {
      with->expect_map("'with'");
      for (const auto& [k, v] : with->entries) {
        if (!tpl.defaults.count(k->scalar))
          throw TaskError(k->where, "template '" + name + "' has no argument '" + k->scalar + "'");
        args[k->scalar] = v;
      }
    }
    for (const auto& a : tpl.argument_order) {
      if (args.count(a)) continue;
      if (tpl.defaults.at(a)->is_null())
        throw TaskError(use.where, "template '" + name + "' needs the argument '" + a + "'");
      args[a] = tpl.defaults.at(a);
    }
    std::string context = "in template '" + name + "' used as '" + as->scalar + "' at " + use.where.str();
    // Only the body sections are instantiated; the header is the template's own.
    auto body = std::make_shared<Node>(*tpl.node);
    body->entries.erase(std::remove_if(body->entries.begin(), body->entries.end(),
                                       [](const auto& kv) {
                                         return kv.first->scalar == "template" ||
                                                kv.first->scalar == "arguments" ||
                                                kv.first->scalar == "description";
                                       }),
                        body->entries.end());
    bodies_.push_back({substitute(body, args, context, instance_nodes_), as->scalar});
  }

  // ----- parameters --------------------------------------------------------------------
  void declare_parameters(const Body& b) {
    NodePtr ps = b.node->get("parameters");
    if (!ps) return;
    ps->expect_map("'parameters'");
    for (const auto& [k, v] : ps->entries) {
      claim(expr_names_, k, k->scalar, "parameter");
      Parameter p;
      p.name = k->scalar;
      p.where = k->where;
      NodePtr value = v;
      if (v->is_map()) {
        v->expect_keys({"value", "tunable", "unit", "min", "max", "description"},
                       "parameter '" + p.name + "'");
        value = v->require("value", "parameter '" + p.name + "'");
        if (auto t = v->get("tunable")) p.tunable = t->as_bool("'tunable'");
        if (auto u = v->get("unit")) p.unit = u->as_scalar("'unit'");
      }
      p.value = constant(value, "the value of parameter '" + p.name + "'");
      if (!std::isfinite(p.value)) throw TaskError(value->where, "parameter '" + p.name + "' is not finite");
      // Every parameter has a finite range: the declared min and max, or the default span
      // around its value (docs/task-format.md): v/10 .. 10 v for v > 0, 10 v .. v/10 for
      // v < 0, -1 .. 1 for 0. A declared bound the default does not fit moves it out.
      const double v0 = p.value;
      p.min = v0 > 0 ? v0 / 10 : v0 < 0 ? v0 * 10 : -1;
      p.max = v0 > 0 ? v0 * 10 : v0 < 0 ? v0 / 10 : 1;
      NodePtr min_node = v->is_map() ? v->get("min") : nullptr,
              max_node = v->is_map() ? v->get("max") : nullptr;
      if (min_node) p.min = constant(min_node, "'min' of " + p.name);
      if (max_node) p.max = constant(max_node, "'max' of " + p.name);
      if (min_node && !max_node && p.max <= p.min) p.max = p.min + std::max(1.0, std::abs(p.min) * 10);
      if (max_node && !min_node && p.min >= p.max) p.min = p.max - std::max(1.0, std::abs(p.max) * 10);
      if (!(p.min < p.max) || !std::isfinite(p.max - p.min))
        throw TaskError(min_node   ? min_node->where
                        : max_node ? max_node->where
                                   : k->where,
                        "parameter '" + p.name + "' has the range [" + number_text(p.min) + ", " +
                            number_text(p.max) + "]: min must be below max and the span finite");
      if (p.value < p.min || p.value > p.max)
        throw TaskError(value->where, "parameter '" + p.name + "' = " + value->scalar +
                                          " is outside its bounds [" + number_text(p.min) + ", " +
                                          number_text(p.max) + "]");
      if (p.tunable) p.index = spec_.tunable_count++;
      params_[p.name] = spec_.parameters.size();
      spec_.parameters.push_back(p);
    }
  }

  /// A numeric value: a number or a constant expression of earlier constant parameters.
  double constant(const NodePtr& n, const std::string& what) {
    ExprPtr e = parse_expression(
        n->as_scalar(what), n->where, [&](const std::string& name, const SourceLocation& at) {
          auto it = params_.find(name);
          if (it != params_.end() && !spec_.parameters[it->second].tunable)
            return num(spec_.parameters[it->second].value);
          throw TaskError(at, what + " must be constant; '" + name + "' is not a constant parameter");
        });
    // Everything but a division by zero folds to a number, which may still overflow.
    if (!e->is_num())
      throw TaskError(n->where, what + " is not a finite number ('" + n->scalar + "' divides by zero)");
    if (!std::isfinite(e->value))
      throw TaskError(n->where, what + " is not a finite number ('" + n->scalar + "')");
    return constant_value(e);
  }

  // ----- coordinates -------------------------------------------------------------------
  void declare_coordinates(const Body& b) {
    NodePtr cs = b.node->get("coordinates");
    if (!cs) return;
    cs->expect_keys({"robot", "feature", "uncertainty"}, "'coordinates'");
    const char* kinds[3] = {"robot", "feature", "uncertainty"};
    for (int k = 0; k < 3; ++k) {
      NodePtr groups = cs->get(kinds[k]);
      if (!groups) continue;
      groups->expect_map(std::string("'coordinates.") + kinds[k] + "'");
      for (const auto& [gk, gv] : groups->entries) {
        check_identifier(gk, gk->scalar, "coordinate group name", true);
        if (auto [it, fresh] = group_names_.emplace(gk->scalar, gk->where); !fresh)
          throw TaskError(gk->where, "duplicate coordinate group '" + gk->scalar + "'; first declared at " +
                                         it->second.str());
        gv->expect_sequence("the entries of coordinate group '" + gk->scalar + "'");
        if (gv->items.empty()) throw TaskError(gv->where, "coordinate group '" + gk->scalar + "' is empty");
        CoordinateGroup g;
        g.name = gk->scalar;
        g.kind = static_cast<VarKind>(k);
        g.where = gk->where;
        for (const auto& e : gv->items) {
          const std::string& entry = e->as_scalar("a coordinate name");
          check_identifier(e, entry, "coordinate name", false);
          claim(expr_names_, e, g.name + "." + entry, "coordinate");
          g.entries.push_back(entry);
        }
        group_decl_.push_back(g);
      }
    }
  }

  void apply_layout(const NodePtr& layout) {
    const char* kinds[3] = {"robot", "feature", "uncertainty"};
    if (layout)
      layout->expect_keys({"robot", "feature", "uncertainty", "outputs", "measurements"}, "'layout'");
    for (int k = 0; k < 3; ++k) {
      std::vector<const CoordinateGroup*> declared;
      for (const auto& g : group_decl_)
        if (static_cast<int>(g.kind) == k) declared.push_back(&g);
      std::vector<const CoordinateGroup*> ordered = declared;
      NodePtr order = layout ? layout->get(kinds[k]) : nullptr;
      if (order) {
        order->expect_sequence(std::string("'layout.") + kinds[k] + "'");
        ordered.clear();
        for (const auto& item : order->items) {
          const std::string& n = item->as_scalar("a group name");
          auto it = std::find_if(declared.begin(), declared.end(),
                                 [&](const CoordinateGroup* g) { return g->name == n; });
          if (it == declared.end())
            throw TaskError(item->where, std::string("layout names '") + n + "', which is not a " + kinds[k] +
                                             " coordinate group");
          if (std::find(ordered.begin(), ordered.end(), *it) != ordered.end())
            throw TaskError(item->where, "layout names group '" + n + "' twice");
          ordered.push_back(*it);
        }
        for (const auto* g : declared)
          if (std::find(ordered.begin(), ordered.end(), g) == ordered.end())
            throw TaskError(order->where, std::string("layout of ") + kinds[k] +
                                              " coordinates leaves out group '" + g->name +
                                              "' (declared at " + g->where.str() + ")");
      }
      int offset = 0;
      for (const auto* g : ordered) {
        CoordinateGroup placed = *g;
        placed.offset = offset;
        offset += placed.size();
        for (const auto& e : placed.entries) {
          Coordinate c;
          c.name = placed.name + "." + e;
          c.group = static_cast<int>(spec_.groups[k].size());
          coord_index_[c.name] = {static_cast<VarKind>(k), static_cast<int>(spec_.coords[k].size())};
          spec_.coords[k].push_back(c);
        }
        spec_.groups[k].push_back(placed);
      }
    }
  }

  ExprPtr resolve_name(const std::string& name, const SourceLocation& at) {
    auto c = coord_index_.find(name);
    if (c != coord_index_.end()) return var(c->second);
    auto p = params_.find(name);
    if (p != params_.end()) {
      const Parameter& par = spec_.parameters[p->second];
      return par.tunable ? var({VarKind::Tunable, par.index}) : num(par.value);
    }
    throw TaskError(at, "unknown coordinate or parameter '" + name + "'");
  }

  ExprPtr expression(const NodePtr& n, const std::string& what) {
    ExprPtr e = parse_expression(
        n->as_scalar(what), n->where,
        [&](const std::string& name, const SourceLocation& at) { return resolve_name(name, at); });
    // Constant parts fold to numbers; what does not fold divides by zero, and a folded
    // number can still be infinite (1e999, exp(1000)). Neither may reach generated code,
    // nor may they appear in the derivatives the generator writes (x * 1e308 * 1e308 is
    // finite for small x, its derivative is not).
    if (const char* why = non_finite_part(e))
      throw TaskError(n->where, what + ": '" + excerpt(n->scalar) + "' " + why);
    std::set<Var> vars;
    collect_vars(e, vars);
    for (const Var& v : vars) {
      if (v.kind == VarKind::Tunable) continue;
      if (const char* why = non_finite_part(derivative(e, v)))
        throw TaskError(
            n->where, what + ": the derivative of '" + n->scalar + "' by '" + spec_.var_name(v) + "' " + why);
    }
    return e;
  }

  const CoordinateGroup* find_group(const std::string& name) const {
    for (const auto& gs : spec_.groups)
      for (const auto& g : gs)
        if (g.name == name) return &g;
    return nullptr;
  }

  // ----- transforms --------------------------------------------------------------------
  Chain transform(const NodePtr& n, const std::string& what) {
    if (n->is_null()) return {};
    if (n->is_sequence()) {
      Chain c;
      for (const auto& item : n->items) {
        Chain part = transform(item, what);
        c.insert(c.end(), part.begin(), part.end());
      }
      return c;
    }
    if (!n->is_map() || n->entries.size() != 1)
      throw TaskError(n->where, what +
                                    ": a transform is a sequence of elements, each a mapping "
                                    "with one of trans, rot_x, rot_y, rot_z, rpy, inv, dh");
    const std::string& op = n->entries[0].first->scalar;
    const NodePtr& arg = n->entries[0].second;
    std::string origin = what + " " + op + " (" + n->where.str() + ")";
    auto elem = [&](Elementary::Kind kind, int axis, ExprPtr amount) {
      Elementary e;
      e.kind = kind;
      e.axis = axis;
      e.amount = std::move(amount);
      e.origin = origin;
      return e;
    };
    if (op == "rot_x" || op == "rot_y" || op == "rot_z")
      return {elem(Elementary::Kind::Rotation, op[4] - 'x', expression(arg, "'" + op + "'"))};
    if (op == "trans") {
      arg->expect_sequence("'trans' (three expressions x, y, z)");
      if (arg->items.size() != 3)
        throw TaskError(arg->where,
                        "'trans' needs 3 entries (x, y, z), got " + std::to_string(arg->items.size()));
      Chain c;
      for (int a = 0; a < 3; ++a)
        c.push_back(elem(Elementary::Kind::Translation, a, expression(arg->items[a], "'trans'")));
      return c;
    }
    if (op == "rpy") return rpy(arg, elem);
    if (op == "inv") return inverse(transform(arg, what));
    if (op == "dh") return dh(arg, elem);
    throw TaskError(
        n->entries[0].first->where,
        "unknown transform element '" + op + "' (expected trans, rot_x, rot_y, rot_z, rpy, inv or dh)");
  }

  /// Trans(x, y, z) Rz(yaw) Ry(pitch) Rx(roll), from named expressions or a 6-entry group.
  template <class Elem>
  Chain rpy(const NodePtr& arg, const Elem& elem) {
    static const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    ExprPtr v[6];
    if (arg->is_scalar()) {
      const CoordinateGroup* g = find_group(arg->scalar);
      if (!g)
        throw TaskError(arg->where, "'rpy' names '" + arg->scalar + "', which is not a coordinate group");
      if (g->size() != 6)
        throw TaskError(arg->where, "'rpy' needs a group of 6 coordinates; '" + g->name + "' has " +
                                        std::to_string(g->size()));
      for (int i = 0; i < 6; ++i) {
        auto it = std::find(g->entries.begin(), g->entries.end(), names[i]);
        if (it == g->entries.end())
          throw TaskError(arg->where, "'rpy' group '" + g->name + "' has no entry '" + names[i] +
                                          "' (needs x, y, z, roll, pitch, yaw)");
        v[i] = resolve_name(g->name + "." + names[i], arg->where);
      }
    } else {
      arg->expect_keys({"x", "y", "z", "roll", "pitch", "yaw"}, "'rpy'");
      for (int i = 0; i < 6; ++i) {
        NodePtr n = arg->get(names[i]);
        v[i] = n ? expression(n, std::string("'rpy.") + names[i] + "'") : num(0);
      }
    }
    return {elem(Elementary::Kind::Translation, 0, v[0]), elem(Elementary::Kind::Translation, 1, v[1]),
            elem(Elementary::Kind::Translation, 2, v[2]), elem(Elementary::Kind::Rotation, 2, v[5]),
            elem(Elementary::Kind::Rotation, 1, v[4]),    elem(Elementary::Kind::Rotation, 0, v[3])};
  }

  /// Serial arm by Denavit-Hartenberg parameters: standard Rz(theta) Tz(d) Tx(a) Rx(alpha),
  /// or modified (Craig) Rx(alpha) Tx(a) Rz(theta) Tz(d).
  template <class Elem>
  Chain dh(const NodePtr& arg, const Elem& elem) {
    arg->expect_keys({"convention", "links"}, "'dh'");
    bool modified = false;
    if (auto c = arg->get("convention")) {
      const std::string& s = c->as_scalar("'convention'");
      if (s == "modified")
        modified = true;
      else if (s != "standard")
        throw TaskError(c->where, "'convention' is 'standard' or 'modified', not '" + s + "'");
    }
    NodePtr links = arg->require("links", "'dh'");
    links->expect_sequence("'dh.links'");
    Chain c;
    for (const auto& l : links->items) {
      l->expect_keys({"theta", "d", "a", "alpha"}, "a DH link");
      auto field = [&](const char* f) {
        NodePtr n = l->get(f);
        return n ? expression(n, std::string("DH '") + f + "'") : num(0);
      };
      ExprPtr theta = field("theta"), d = field("d"), a = field("a"), alpha = field("alpha");
      if (modified)
        c.insert(c.end(),
                 {elem(Elementary::Kind::Rotation, 0, alpha), elem(Elementary::Kind::Translation, 0, a),
                  elem(Elementary::Kind::Rotation, 2, theta), elem(Elementary::Kind::Translation, 2, d)});
      else
        c.insert(c.end(),
                 {elem(Elementary::Kind::Rotation, 2, theta), elem(Elementary::Kind::Translation, 2, d),
                  elem(Elementary::Kind::Translation, 0, a), elem(Elementary::Kind::Rotation, 0, alpha)});
    }
    return c;
  }

  // ----- frames and joints -------------------------------------------------------------
  struct PendingFrame {
    NodePtr parent;  // for objects
    NodePtr pose;
  };

  void declare_frames(const Body& b) {
    if (spec_.frames.empty()) {
      Frame w;
      w.name = "world";
      spec_.frames.push_back(w);
      frame_names_["world"] = SourceLocation{"<built-in>", 0, 0, {}};
      pending_.push_back({});
    }
    NodePtr objs = b.node->get("objects");
    if (!objs) return;
    objs->expect_map("'objects'");
    for (const auto& [k, v] : objs->entries) {
      const std::string& name = k->scalar;
      claim(frame_names_, k, name, "object");
      v->expect_keys({"parent", "pose", "handles", "description"}, "object '" + name + "'");
      Frame f;
      f.name = name;
      f.kind = Frame::Kind::Object;
      f.where = k->where;
      int index = static_cast<int>(spec_.frames.size());
      spec_.frames.push_back(f);
      pending_.push_back({v->require("parent", "object '" + name + "'"), v->get("pose")});
      if (auto hs = v->get("handles")) {
        hs->expect_map("the handles of object '" + name + "'");
        for (const auto& [hk, hv] : hs->entries) {
          check_identifier(hk, hk->scalar, "handle name", false);
          Frame h;
          h.name = name + "." + hk->scalar;
          claim(frame_names_, hk, h.name, "handle");
          h.kind = Frame::Kind::Handle;
          h.parent = index;
          h.where = hk->where;
          spec_.frames.push_back(h);
          pending_.push_back({nullptr, hv});
        }
      }
    }
  }

  int frame_index(const NodePtr& at, const std::string& name, const std::string& what) {
    // Lookups by name are hashed (a file may hold tens of thousands of frames).
    if (frame_lookup_.size() != spec_.frames.size())
      for (size_t i = frame_lookup_.size(); i < spec_.frames.size(); ++i)
        frame_lookup_.emplace(spec_.frames[i].name, static_cast<int>(i));
    if (auto it = frame_lookup_.find(name); it != frame_lookup_.end()) return it->second;
    throw TaskError(at->where, what + " names '" + name +
                                   "', which is no frame (world, an object or "
                                   "a handle 'object.handle')");
  }

  void declare_joints(const Body& b) {
    NodePtr js = b.node->get("joints");
    if (!js) return;
    js->expect_map("'joints'");
    for (const auto& [k, v] : js->entries) {
      claim(frame_names_, k, k->scalar, "joint");
      v->expect_keys({"from", "to", "pose", "description"}, "joint '" + k->scalar + "'");
      Joint j;
      j.name = k->scalar;
      j.where = k->where;
      pending_joints_.push_back({v->require("from", "joint '" + j.name + "'"),
                                 v->require("to", "joint '" + j.name + "'"), v->get("pose")});
      spec_.joints.push_back(j);
    }
  }

  void resolve_frames() {
    for (size_t i = 1; i < spec_.frames.size(); ++i) {
      Frame& f = spec_.frames[i];
      const PendingFrame& p = pending_[i];
      if (p.parent) {
        f.parent = frame_index(p.parent, p.parent->as_scalar("'parent'"), "the parent of '" + f.name + "'");
      }
      f.pose_in_parent = p.pose ? finite(normalize(transform(p.pose, f.name)), p.pose->where) : Chain{};
    }
    // Every frame must reach world through its parents (each frame visited once).
    std::vector<char> state(spec_.frames.size(), 0);  // 0 unknown, 1 on the current path, 2 reaches world
    state[0] = 2;
    for (size_t i = 1; i < spec_.frames.size(); ++i) {
      std::vector<int> path;
      int at = static_cast<int>(i);
      while (state[at] == 0) {
        state[at] = 1;
        path.push_back(at);
        at = spec_.frames[at].parent;
      }
      if (state[at] == 1)
        throw TaskError(spec_.frames[i].where, "frame '" + spec_.frames[i].name +
                                                   "' is in a cycle of parents and never reaches world");
      for (int f : path) state[f] = 2;
    }
    for (size_t i = 0; i < spec_.joints.size(); ++i) {
      Joint& j = spec_.joints[i];
      const auto& p = pending_joints_[i];
      j.from = frame_index(p.from, p.from->as_scalar("'from'"), "joint '" + j.name + "'");
      j.to = frame_index(p.to, p.to->as_scalar("'to'"), "joint '" + j.name + "'");
      if (j.from == j.to) throw TaskError(p.to->where, "joint '" + j.name + "' connects a frame to itself");
      j.pose = p.pose ? finite(normalize(transform(p.pose, "joint " + j.name)), p.pose->where) : Chain{};
    }
  }

  /// A chain whose constant poses (products of the constant elementaries) are finite.
  static Chain finite(Chain c, const SourceLocation& at) {
    for (const auto& e : c)
      if (e.kind == Elementary::Kind::Constant && !(e.constant.R.allFinite() && e.constant.p.allFinite()))
        throw TaskError(
            at, "the constant pose " + excerpt(e.origin) + " is not finite (its translations overflow)");
    return c;
  }

  /// Chain from frame a to frame b along the frame tree (through their common ancestor).
  Chain tree_path(int a, int b, std::vector<std::string>& steps) const {
    auto ancestors = [&](int f) {
      std::vector<int> up{f};
      while (f != 0) up.push_back(f = spec_.frames[f].parent);
      return up;
    };
    std::vector<int> ua = ancestors(a), ub = ancestors(b);
    int common = 0;
    for (int f : ua)
      if (std::find(ub.begin(), ub.end(), f) != ub.end()) {
        common = f;
        break;
      }
    Chain c;
    for (int f = a; f != common; f = spec_.frames[f].parent) {
      Chain up = inverse(spec_.frames[f].pose_in_parent);
      c.insert(c.end(), up.begin(), up.end());
      steps.push_back(spec_.frames[f].name + " -> " + spec_.frames[spec_.frames[f].parent].name +
                      "  (inverse pose of " + spec_.frames[f].name + ")");
    }
    std::vector<int> down;
    for (int f = b; f != common; f = spec_.frames[f].parent) down.push_back(f);
    for (auto it = down.rbegin(); it != down.rend(); ++it) {
      const Chain& d = spec_.frames[*it].pose_in_parent;
      c.insert(c.end(), d.begin(), d.end());
      steps.push_back(spec_.frames[spec_.frames[*it].parent].name + " -> " + spec_.frames[*it].name +
                      "  (pose of " + spec_.frames[*it].name + ")");
    }
    return c;
  }

  void declare_loops(const Body& b) {
    NodePtr ls = b.node->get("loops");
    if (!ls) return;
    ls->expect_map("'loops'");
    for (const auto& [k, v] : ls->entries) {
      check_identifier(k, k->scalar, "loop name", true);
      if (auto [it, fresh] = loop_names_.emplace(k->scalar, k->where); !fresh)
        throw TaskError(k->where,
                        "duplicate loop '" + k->scalar + "'; first declared at " + it->second.str());
      v->expect_sequence("loop '" + k->scalar + "' (an ordered list of frames and joints)");
      Loop loop;
      loop.name = k->scalar;
      loop.where = k->where;
      if (v->items.size() < 3)
        throw TaskError(v->where, "loop '" + loop.name + "' needs at least a frame, a joint and a frame");
      // Resolve each item to a frame or a joint.
      struct Item {
        int frame = -1, joint = -1;
        NodePtr at;
      };
      std::vector<Item> items;
      for (const auto& it : v->items) {
        const std::string& name = it->as_scalar("a loop item");
        loop.items.push_back(name);
        Item item;
        item.at = it;
        if (joint_lookup_.size() != spec_.joints.size())
          for (size_t j = joint_lookup_.size(); j < spec_.joints.size(); ++j)
            joint_lookup_.emplace(spec_.joints[j].name, static_cast<int>(j));
        if (auto j = joint_lookup_.find(name); j != joint_lookup_.end()) item.joint = j->second;
        if (item.joint < 0) item.frame = frame_index(it, name, "loop '" + loop.name + "'");
        items.push_back(item);
      }
      if (items.front().frame < 0 || items.back().frame < 0)
        throw TaskError(v->where, "loop '" + loop.name + "' must start and end with a frame, not a joint");
      if (items.front().frame != items.back().frame)
        throw TaskError(v->where, "loop '" + loop.name +
                                      "' does not close back to its start: it starts at '" +
                                      loop.items.front() + "' and ends at '" + loop.items.back() + "'");
      int joints_used = 0;
      for (size_t i = 0; i + 1 < items.size(); ++i) {
        const Item& a = items[i];
        const Item& b2 = items[i + 1];
        if (a.frame >= 0 && b2.frame >= 0) {
          Chain part = tree_path(a.frame, b2.frame, loop.steps);
          loop.chain.insert(loop.chain.end(), part.begin(), part.end());
        } else if (a.joint >= 0 && b2.joint >= 0) {
          throw TaskError(b2.at->where, "loop '" + loop.name + "': two joints in a row ('" + loop.items[i] +
                                            "', '" + loop.items[i + 1] + "') need a frame between them");
        } else if (b2.joint >= 0) {
          const Joint& j = spec_.joints[b2.joint];
          if (i + 2 >= items.size()) continue;  // caught by the front/back check above
          int next = items[i + 2].frame;
          ++joints_used;
          if (a.frame == j.from && next == j.to) {
            loop.chain.insert(loop.chain.end(), j.pose.begin(), j.pose.end());
            loop.steps.push_back(spec_.frames[j.from].name + " -> " + spec_.frames[j.to].name + "  (joint " +
                                 j.name + ")");
          } else if (a.frame == j.to && next == j.from) {
            Chain inv = inverse(j.pose);
            loop.chain.insert(loop.chain.end(), inv.begin(), inv.end());
            loop.steps.push_back(spec_.frames[j.to].name + " -> " + spec_.frames[j.from].name +
                                 "  (inverse of joint " + j.name + ")");
          } else {
            throw TaskError(b2.at->where, "loop '" + loop.name + "': joint '" + j.name + "' connects '" +
                                              spec_.frames[j.from].name + "' and '" +
                                              spec_.frames[j.to].name + "', not '" + loop.items[i] +
                                              "' and '" + loop.items[i + 2] + "'");
          }
        }
      }
      if (joints_used == 0)
        throw TaskError(v->where, "loop '" + loop.name +
                                      "' contains no joint: a path through the frame tree "
                                      "alone is always closed and constrains nothing");
      loop.chain = finite(normalize(loop.chain), loop.where);
      spec_.loops.push_back(loop);
    }
  }

  // ----- outputs -----------------------------------------------------------------------
  void declare_outputs(const Body& b, const char* section, std::vector<OutputEquation>& out, bool is_output) {
    NodePtr os = b.node->get(section);
    if (!os) return;
    os->expect_sequence(std::string("'") + section + "'");
    for (const auto& o : os->items) {
      std::string what = is_output ? "an output" : "a measurement";
      o->expect_keys({"name", "expr", "measured", "domain", "tolerance", "unit", "description"}, what);
      OutputEquation eq;
      NodePtr name = o->require("name", what);
      eq.name = name->as_scalar("'name'");
      check_identifier(name, eq.name, "output name", true);
      eq.where = name->where;
      NodePtr ex = o->require("expr", what + " '" + eq.name + "'");
      eq.text = ex->as_scalar("'expr'");
      eq.expr = expression(ex, "'expr'");
      std::set<Var> vars;
      collect_vars(eq.expr, vars);
      for (const Var& v : vars)
        if (v.kind == VarKind::Uncertainty)
          throw TaskError(ex->where, std::string(is_output ? "output" : "measurement") + " '" + eq.name +
                                         "' depends on the uncertainty coordinate '" + spec_.var_name(v) +
                                         "'; outputs and measurements are functions of robot and feature "
                                         "coordinates only");
      if (auto t = o->get("tolerance")) {
        eq.tolerance = constant(t, "'tolerance' of '" + eq.name + "'");
        if (!(eq.tolerance > 0)) throw TaskError(t->where, "'tolerance' of '" + eq.name + "' must be > 0");
      }
      if (auto un = o->get("unit")) eq.unit = un->as_scalar("'unit'");
      if (auto dom = o->get("domain")) {
        dom->expect_sequence("'domain' of '" + eq.name + "' (a list of {expr, min, max})");
        for (const auto& d : dom->items) {
          d->expect_keys({"expr", "min", "max"}, "a domain bound of '" + eq.name + "'");
          DomainBound bound;
          NodePtr be = d->require("expr", "a domain bound of '" + eq.name + "'");
          bound.text = be->as_scalar("'expr'");
          bound.expr = expression(be, "'expr'");
          std::set<Var> bvars;
          collect_vars(bound.expr, bvars);
          for (const Var& v : bvars)
            if (v.kind == VarKind::Uncertainty)
              throw TaskError(be->where, "the domain of '" + eq.name +
                                             "' depends on the uncertainty coordinate '" + spec_.var_name(v) +
                                             "'");
          if (auto m = d->get("min")) bound.min = constant(m, "'min'");
          if (auto m = d->get("max")) bound.max = constant(m, "'max'");
          if (!d->get("min") && !d->get("max"))
            throw TaskError(d->where, "a domain bound of '" + eq.name + "' needs 'min', 'max' or both");
          if (bound.min > bound.max)
            throw TaskError(d->where, "domain bound of '" + eq.name + "' has min > max");
          eq.domain.push_back(bound);
        }
      }
      auto add_to = [&](std::vector<OutputEquation>& list, const char* kind) {
        for (const auto& e : list)
          if (e.name == eq.name)
            throw TaskError(name->where, std::string("duplicate ") + kind + " '" + eq.name +
                                             "'; first declared at " + e.where.str());
        list.push_back(eq);
      };
      add_to(out, is_output ? "output" : "measurement");
      if (is_output) {
        NodePtr m = o->get("measured");
        if (m && m->as_bool("'measured'")) add_to(spec_.measurements, "measurement");
      } else if (o->get("measured")) {
        throw TaskError(o->get("measured")->where, "'measured' belongs to outputs, not measurements");
      }
    }
  }

  void order_outputs(const NodePtr& layout) {
    // Measurements follow 'layout.measurements'; without it, a measurement that is also an
    // output takes its output's place and the others follow in declaration order.
    auto reorder = [&](std::vector<OutputEquation>& list, const char* key) {
      NodePtr order = layout ? layout->get(key) : nullptr;
      if (!order) return;
      order->expect_sequence(std::string("'layout.") + key + "'");
      std::vector<OutputEquation> sorted;
      std::vector<bool> taken(list.size(), false);
      for (const auto& item : order->items) {
        const std::string& p = item->as_scalar("an output name or prefix");
        size_t before = sorted.size();
        for (size_t i = 0; i < list.size(); ++i) {
          bool match = list[i].name == p || list[i].name.rfind(p + ".", 0) == 0;
          if (!match) continue;
          if (taken[i])
            throw TaskError(item->where, "'" + list[i].name + "' is matched twice in 'layout." + key + "'");
          taken[i] = true;
          sorted.push_back(list[i]);
        }
        if (sorted.size() == before)
          throw TaskError(item->where,
                          std::string("'layout.") + key + "' names '" + p + "', which matches nothing");
      }
      for (size_t i = 0; i < list.size(); ++i)
        if (!taken[i])
          throw TaskError(order->where,
                          std::string("'layout.") + key + "' leaves out '" + list[i].name + "'");
      list = sorted;
    };
    reorder(spec_.outputs, "outputs");
    if (layout && layout->get("measurements")) {
      reorder(spec_.measurements, "measurements");
    } else {
      std::unordered_map<std::string, size_t> place;
      for (size_t i = 0; i < spec_.outputs.size(); ++i) place.emplace(spec_.outputs[i].name, i);
      auto rank = [&](const OutputEquation& m) {
        auto it = place.find(m.name);
        return it == place.end() ? spec_.outputs.size() : it->second;
      };
      std::stable_sort(spec_.measurements.begin(), spec_.measurements.end(),
                       [&](const OutputEquation& a, const OutputEquation& b) { return rank(a) < rank(b); });
    }
  }

  // ----- nominal configuration, platform -----------------------------------------------
  void declare_nominal(const Body& b) {
    NodePtr ns = b.node->get("nominal");
    if (!ns) return;
    ns->expect_map("'nominal'");
    for (const auto& [k, v] : ns->entries) {
      auto it = coord_index_.find(k->scalar);
      if (it == coord_index_.end())
        throw TaskError(k->where, "'nominal' names '" + k->scalar + "', which is not a coordinate");
      if (!nominal_set_.insert(k->scalar).second)
        throw TaskError(k->where, "nominal value of '" + k->scalar + "' given twice");
      const double value = constant(v, "the nominal value of '" + k->scalar + "'");
      if (!std::isfinite(value))
        throw TaskError(v->where, "the nominal value of '" + k->scalar + "' is not finite");
      spec_.coords[static_cast<int>(it->second.kind)][it->second.index].nominal = value;
      nominal_where_[k->scalar] = v->where;
    }
  }

  /// `range: {name: [min, max]}`: the plausible span of a coordinate (joint limits); the
  /// default is +-kDefaultCoordinateSpan. The nominal value must lie inside.
  void declare_range(const Body& b) {
    NodePtr rs = b.node->get("range");
    if (!rs) return;
    rs->expect_map("'range'");
    for (const auto& [k, v] : rs->entries) {
      auto it = coord_index_.find(k->scalar);
      if (it == coord_index_.end())
        throw TaskError(k->where, "'range' names '" + k->scalar + "', which is not a coordinate");
      if (!range_set_.insert(k->scalar).second && !b.instance.empty())
        throw TaskError(k->where, "the range of '" + k->scalar + "' is given twice; first at " +
                                      range_where_[k->scalar].str());
      v->expect_sequence("the range of '" + k->scalar + "' ([min, max])");
      if (v->items.size() != 2)
        throw TaskError(v->where, "the range of '" + k->scalar + "' needs 2 entries [min, max], got " +
                                      std::to_string(v->items.size()));
      const double lo = constant(v->items[0], "the minimum of '" + k->scalar + "'");
      const double hi = constant(v->items[1], "the maximum of '" + k->scalar + "'");
      if (!(lo < hi))
        throw TaskError(v->where, "the range of '" + k->scalar + "' is [" + number_text(lo) + ", " +
                                      number_text(hi) + "]: min must be below max");
      Coordinate& c = spec_.coords[static_cast<int>(it->second.kind)][it->second.index];
      c.min = lo;
      c.max = hi;
      range_where_[k->scalar] = v->where;
    }
  }

  void check_nominal_in_range() {
    for (const auto& cs : spec_.coords)
      for (const auto& c : cs) {
        if (c.nominal >= c.min && c.nominal <= c.max) continue;
        auto n = nominal_where_.find(c.name);
        auto r = range_where_.find(c.name);
        throw TaskError(n != nominal_where_.end() ? n->second
                        : r != range_where_.end() ? r->second
                                                  : SourceLocation{spec_.source_file, 1, 1, {}},
                        "the nominal value " + number_text(c.nominal) + " of '" + c.name +
                            "' is outside its range [" + number_text(c.min) + ", " + number_text(c.max) +
                            "]");
      }
  }

  static std::string number_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
  }

  void declare_platform(const Body& b) {
    NodePtr p = b.node->get("platform");
    if (!p) return;
    p->expect_keys({"differential_drive"}, "'platform'");
    NodePtr dd = p->require("differential_drive", "'platform'");
    dd->expect_keys({"x", "y", "psi", "wheel_radius", "track"}, "'differential_drive'");
    if (spec_.drive.present)
      throw TaskError(dd->where, "a second differential drive; the first is at " + spec_.drive.where.str());
    auto robot_coord = [&](const char* key) {
      NodePtr n = dd->require(key, "'differential_drive'");
      auto it = coord_index_.find(n->as_scalar(key));
      if (it == coord_index_.end() || it->second.kind != VarKind::Robot)
        throw TaskError(n->where, std::string("differential_drive.") + key +
                                      " must name a robot coordinate, not '" + n->scalar + "'");
      return it->second.index;
    };
    auto param = [&](const char* key) {
      NodePtr n = dd->require(key, "'differential_drive'");
      if (!params_.count(n->as_scalar(key)))
        throw TaskError(n->where, std::string("differential_drive.") + key + " must name a parameter, not '" +
                                      n->scalar + "'");
      return n->scalar;
    };
    spec_.drive.present = true;
    spec_.drive.where = dd->where;
    spec_.drive.x = robot_coord("x");
    spec_.drive.y = robot_coord("y");
    spec_.drive.psi = robot_coord("psi");
    if (spec_.drive.x == spec_.drive.y || spec_.drive.x == spec_.drive.psi ||
        spec_.drive.y == spec_.drive.psi)
      throw TaskError(dd->where,
                      "differential_drive: x, y and psi must be three different robot coordinates");
    spec_.drive.radius = param("wheel_radius");
    spec_.drive.track = param("track");
  }

  // ----- structure checks --------------------------------------------------------------
  /// Each loop must own exactly one 6-entry feature group (L_f block diagonal and square),
  /// and every feature group must belong to a loop.
  /// Generated index constants spell 'a.b' as 'a_b': two names must not collide there.
  void check_identifiers() {
    auto check = [&](const std::vector<std::pair<std::string, SourceLocation>>& names, const char* what) {
      std::map<std::string, std::string> seen;
      for (const auto& [name, where] : names) {
        std::string id = name;
        std::replace(id.begin(), id.end(), '.', '_');
        auto [it, fresh] = seen.emplace(id, name);
        if (!fresh)
          throw TaskError(where, std::string(what) + " names '" + it->second + "' and '" + name +
                                     "' both become the C++ identifier '" + id + "'; rename one");
      }
    };
    for (int k = 0; k < 3; ++k) {
      std::vector<std::pair<std::string, SourceLocation>> n;
      for (const auto& c : spec_.coords[k]) n.emplace_back(c.name, spec_.groups[k][c.group].where);
      check(n, "coordinate");
    }
    std::vector<std::pair<std::string, SourceLocation>> pn, on, mn;
    for (const auto& p : spec_.parameters)
      if (p.tunable) pn.emplace_back(p.name, p.where);
    for (const auto& o : spec_.outputs) on.emplace_back(o.name, o.where);
    for (const auto& o : spec_.measurements) mn.emplace_back(o.name, o.where);
    check(pn, "parameter");
    check(on, "output");
    check(mn, "measurement");
  }

  void check_features() {
    auto& groups = spec_.groups[1];
    std::vector<int> owner(groups.size(), -1);
    for (size_t li = 0; li < spec_.loops.size(); ++li) {
      Loop& loop = spec_.loops[li];
      std::set<Var> vars;
      for (const auto& e : loop.chain)
        if (e.amount) collect_vars(e.amount, vars);
      std::set<int> used_groups;
      int used = 0;
      for (const Var& v : vars)
        if (v.kind == VarKind::Feature) {
          used_groups.insert(spec_.coords[1][v.index].group);
          ++used;
        }
      if (used_groups.size() != 1)
        throw TaskError(loop.where, "loop '" + loop.name +
                                        "' must depend on the coordinates of exactly one "
                                        "feature group; it uses " +
                                        std::to_string(used_groups.size()));
      int g = *used_groups.begin();
      if (groups[g].size() != 6 || used != 6)
        throw TaskError(loop.where, "loop '" + loop.name + "' uses " + std::to_string(used) + " of the " +
                                        std::to_string(groups[g].size()) + " coordinates of feature group '" +
                                        groups[g].name +
                                        "'; a loop needs exactly 6 (one per degree of freedom)");
      if (owner[g] >= 0)
        throw TaskError(loop.where, "feature group '" + groups[g].name + "' is used by loops '" +
                                        spec_.loops[owner[g]].name + "' and '" + loop.name +
                                        "'; each loop owns its own");
      owner[g] = static_cast<int>(li);
      loop.feature_group = g;
    }
    for (size_t g = 0; g < groups.size(); ++g)
      if (owner[g] < 0)
        throw TaskError(groups[g].where, "feature group '" + groups[g].name + "' appears in no loop");
    std::sort(spec_.loops.begin(), spec_.loops.end(),
              [](const Loop& a, const Loop& b) { return a.feature_group < b.feature_group; });
    for (size_t i = 0; i < spec_.loops.size(); ++i) spec_.loops[i].row = static_cast<int>(6 * i);
    if (spec_.coords[0].empty())
      throw TaskError(SourceLocation{spec_.source_file, 1, 1, {}}, "the task declares no robot coordinates");
  }

  TaskSpec spec_;
  std::vector<Body> bodies_;
  std::map<std::string, Template> templates_;
  std::map<std::string, SourceLocation> expr_names_, frame_names_;
  std::map<std::string, size_t> params_;
  std::vector<CoordinateGroup> group_decl_;
  std::map<std::string, Var> coord_index_;
  std::vector<PendingFrame> pending_;
  struct PendingJoint {
    NodePtr from, to, pose;
  };
  std::vector<PendingJoint> pending_joints_;
  std::set<std::string> nominal_set_, range_set_;
  size_t instance_nodes_ = 0;
  std::map<std::string, SourceLocation> range_where_, nominal_where_, loop_names_, group_names_;
  std::unordered_map<std::string, int> frame_lookup_, joint_lookup_;
};

}  // namespace

TaskSpec load_task(const std::string& path) {
  return Loader().load(path);
}

}  // namespace tasc::taskc
