#include "document.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace tasc::taskc {

std::string SourceLocation::str() const {
  std::ostringstream s;
  s << (file.empty() ? "<input>" : file);
  if (line > 0) s << ':' << line << ':' << column;
  return s.str();
}

static std::string format_error(const SourceLocation& where, const std::string& message) {
  std::string s = where.str() + ": error: " + message;
  if (!where.context.empty()) s += " (" + where.context + ")";
  return s;
}

TaskError::TaskError(const SourceLocation& where, const std::string& message)
    : std::runtime_error(format_error(where, message)), where_(where), message_(message) {}

const char* Node::kind_name() const {
  switch (kind) {
    case Kind::Null: return "nothing";
    case Kind::Scalar: return "a scalar";
    case Kind::Sequence: return "a sequence";
    case Kind::Map: return "a mapping";
  }
  return "?";
}

NodePtr Node::get(const std::string& key) const {
  if (kind != Kind::Map) return nullptr;
  for (const auto& [k, v] : entries)
    if (k->scalar == key) return v;
  return nullptr;
}

NodePtr Node::require(const std::string& key, const std::string& what) const {
  expect_map(what);
  NodePtr v = get(key);
  if (!v) throw TaskError(where, what + " needs the field '" + key + "'");
  return v;
}

const std::string& Node::as_scalar(const std::string& what) const {
  if (kind != Kind::Scalar)
    throw TaskError(where, "expected a scalar for " + what + ", found " + kind_name());
  return scalar;
}

double Node::as_number(const std::string& what) const {
  const std::string& s = as_scalar(what);
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    throw TaskError(where, "expected a number for " + what + ", found '" + s + "'");
  return v;
}

bool Node::as_bool(const std::string& what) const {
  const std::string& s = as_scalar(what);
  if (s == "true" || s == "yes") return true;
  if (s == "false" || s == "no") return false;
  throw TaskError(where, "expected true or false for " + what + ", found '" + s + "'");
}

void Node::expect_map(const std::string& what) const {
  if (kind != Kind::Map) throw TaskError(where, "expected a mapping for " + what + ", found " + kind_name());
}

void Node::expect_sequence(const std::string& what) const {
  if (kind != Kind::Sequence)
    throw TaskError(where, "expected a sequence for " + what + ", found " + kind_name());
}

void Node::expect_keys(const std::vector<std::string>& allowed, const std::string& what) const {
  expect_map(what);
  for (const auto& [k, v] : entries) {
    if (std::find(allowed.begin(), allowed.end(), k->scalar) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw TaskError(k->where, "unknown field '" + k->scalar + "' in " + what + " (allowed: " + list + ")");
    }
  }
}

namespace {

NodePtr convert(const YAML::Node& y, const std::string& file, const std::string& text) {
  auto n = std::make_shared<Node>();
  const YAML::Mark m = y.Mark();
  n->where.file = file;
  n->where.line = m.line + 1;
  n->where.column = m.column + 1;
  // yaml-cpp marks a quoted scalar at its opening quote; columns inside the scalar (an
  // expression's parse error) count from its first character.
  if (y.IsScalar() && m.pos >= 0 && static_cast<size_t>(m.pos) < text.size() &&
      (text[static_cast<size_t>(m.pos)] == '"' || text[static_cast<size_t>(m.pos)] == '\''))
    ++n->where.column;
  switch (y.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null: n->kind = Node::Kind::Null; break;
    case YAML::NodeType::Scalar:
      n->kind = Node::Kind::Scalar;
      n->scalar = y.Scalar();
      break;
    case YAML::NodeType::Sequence:
      n->kind = Node::Kind::Sequence;
      for (const auto& item : y) n->items.push_back(convert(item, file, text));
      break;
    case YAML::NodeType::Map:
      n->kind = Node::Kind::Map;
      for (const auto& kv : y) {
        NodePtr key = convert(kv.first, file, text);
        if (!key->is_scalar()) throw TaskError(key->where, "mapping keys must be scalars");
        for (const auto& [k, v] : n->entries)
          if (k->scalar == key->scalar)
            throw TaskError(key->where,
                            "duplicate key '" + key->scalar + "' (first at " + k->where.str() + ")");
        n->entries.emplace_back(key, convert(kv.second, file, text));
      }
      break;
  }
  return n;
}

}  // namespace

NodePtr parse_document(const std::string& text, const std::string& file_name) {
  try {
    return convert(YAML::Load(text), file_name, text);
  } catch (const YAML::Exception& e) {
    SourceLocation at{file_name, e.mark.line + 1, e.mark.column + 1, {}};
    throw TaskError(at, "YAML syntax: " + e.msg);
  }
}

NodePtr load_document(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw TaskError(SourceLocation{path, 0, 0, {}}, "cannot open task file");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_document(buf.str(), path);
}

namespace {

std::string substitute_text(const Node& n, const std::string& text, const Arguments& args) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    size_t open = text.find("${", i);
    if (open == std::string::npos) {
      out += text.substr(i);
      break;
    }
    size_t close = text.find('}', open);
    if (close == std::string::npos) throw TaskError(n.where, "unterminated '${' in '" + text + "'");
    std::string name = text.substr(open + 2, close - open - 2);
    auto it = args.find(name);
    if (it == args.end()) throw TaskError(n.where, "unknown template argument '${" + name + "}'");
    if (!it->second->is_scalar())
      throw TaskError(n.where, "template argument '" + name + "' is " + it->second->kind_name() +
                                   " and cannot be spliced into the text '" + text + "'");
    out += text.substr(i, open - i) + it->second->scalar;
    i = close + 1;
  }
  return out;
}

}  // namespace

NodePtr substitute(const NodePtr& body, const Arguments& args, const std::string& context) {
  if (body->is_scalar()) {
    const std::string& s = body->scalar;
    if (s.size() > 3 && s.rfind("${", 0) == 0 && s.back() == '}' && s.find("${", 2) == std::string::npos) {
      auto it = args.find(s.substr(2, s.size() - 3));
      if (it == args.end())
        throw TaskError(SourceLocation{body->where.file, body->where.line, body->where.column, context},
                        "unknown template argument '" + s + "'");
      return it->second;  // whole-subtree argument keeps the caller's location
    }
  }
  auto n = std::make_shared<Node>(*body);
  if (n->where.context.empty()) n->where.context = context;
  switch (n->kind) {
    case Node::Kind::Null: break;
    case Node::Kind::Scalar: n->scalar = substitute_text(*n, n->scalar, args); break;
    case Node::Kind::Sequence:
      for (auto& item : n->items) item = substitute(item, args, context);
      break;
    case Node::Kind::Map:
      for (auto& [k, v] : n->entries) {
        k = substitute(k, args, context);
        if (!k->is_scalar()) throw TaskError(k->where, "mapping keys must be scalars");
        v = substitute(v, args, context);
      }
      for (size_t a = 0; a < n->entries.size(); ++a)
        for (size_t b = 0; b < a; ++b)
          if (n->entries[a].first->scalar == n->entries[b].first->scalar)
            throw TaskError(n->entries[a].first->where,
                            "duplicate key '" + n->entries[a].first->scalar + "'");
      break;
  }
  return n;
}

}  // namespace tasc::taskc
