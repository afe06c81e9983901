#include "document.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace tasc::taskc {

namespace fs = std::filesystem;

std::string SourceLocation::str() const {
  std::ostringstream s;
  s << (file.empty() ? "<input>" : file);
  if (line > 0) s << ':' << line << ':' << column;
  return s.str();
}

std::string excerpt(const std::string& text) {
  return text.size() <= 80 ? text
                           : text.substr(0, 60) + "... (" + std::to_string(text.size()) + " characters)";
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

/// YAML tree -> located tree. Aliases are expanded (a task file names each node once), so
/// the expansion is bounded: a node that contains its own alias is a cycle, and the
/// expanded file has at most limits::kYamlNodes nodes and limits::kYamlDepth levels.
class Converter {
 public:
  Converter(const std::string& file, const std::string& text) : file_(file), text_(text) {}

  NodePtr convert(const YAML::Node& y) {
    auto n = std::make_shared<Node>();
    const YAML::Mark m = y.Mark();
    n->where.file = file_;
    n->where.line = m.line + 1;
    n->where.column = m.column + 1;
    // yaml-cpp marks a quoted scalar at its opening quote; columns inside the scalar (an
    // expression's parse error) count from its first character.
    if (y.IsScalar() && m.pos >= 0 && static_cast<size_t>(m.pos) < text_.size() &&
        (text_[static_cast<size_t>(m.pos)] == '"' || text_[static_cast<size_t>(m.pos)] == '\''))
      ++n->where.column;
    if (++nodes_ > limits::kYamlNodes)
      throw TaskError(n->where, "the file has more than " + std::to_string(limits::kYamlNodes) +
                                    " YAML nodes with its aliases expanded (the limit; an alias bomb?)");
    if (y.IsSequence() || y.IsMap()) {
      for (const auto& outer : path_)
        if (outer.is(y)) throw TaskError(n->where, "an alias refers to a node that contains it (a cycle)");
      if (path_.size() >= static_cast<size_t>(limits::kYamlDepth))
        throw TaskError(n->where, "sequences and mappings nested deeper than " +
                                      std::to_string(limits::kYamlDepth) + " levels (the limit)");
      path_.push_back(y);
    }
    switch (y.Type()) {
      case YAML::NodeType::Undefined:
      case YAML::NodeType::Null: n->kind = Node::Kind::Null; break;
      case YAML::NodeType::Scalar:
        n->kind = Node::Kind::Scalar;
        n->scalar = y.Scalar();
        break;
      case YAML::NodeType::Sequence:
        n->kind = Node::Kind::Sequence;
        for (const auto& item : y) n->items.push_back(convert(item));
        break;
      case YAML::NodeType::Map: {
        n->kind = Node::Kind::Map;
        std::unordered_map<std::string, size_t> seen;
        for (const auto& kv : y) {
          NodePtr key = convert(kv.first);
          if (!key->is_scalar()) throw TaskError(key->where, "mapping keys must be scalars");
          auto [it, fresh] = seen.emplace(key->scalar, n->entries.size());
          if (!fresh)
            throw TaskError(key->where, "duplicate key '" + key->scalar + "' (first at " +
                                            n->entries[it->second].first->where.str() + ")");
          n->entries.emplace_back(key, convert(kv.second));
        }
        break;
      }
    }
    if (y.IsSequence() || y.IsMap()) path_.pop_back();
    return n;
  }

 private:
  const std::string& file_;
  const std::string& text_;
  size_t nodes_ = 0;
  std::vector<YAML::Node> path_;  // the sequences and mappings being converted
};

/// CR LF and a lone CR (old Mac files) become LF; yaml-cpp reads a lone CR as no line end.
std::string normalize_line_ends(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\r') {
      out += text[i];
      continue;
    }
    out += '\n';
    if (i + 1 < text.size() && text[i + 1] == '\n') ++i;
  }
  return out;
}

}  // namespace

NodePtr parse_document(const std::string& raw, const std::string& file_name) {
  if (raw.size() > limits::kFileBytes)
    throw TaskError(SourceLocation{file_name, 0, 0, {}}, "the file has " + std::to_string(raw.size()) +
                                                             " bytes, more than the limit of " +
                                                             std::to_string(limits::kFileBytes) + " (2 MiB)");
  const std::string text = normalize_line_ends(raw);
  try {
    return Converter(file_name, text).convert(YAML::Load(text));
  } catch (const YAML::Exception& e) {
    SourceLocation at{file_name, e.mark.line + 1, e.mark.column + 1, {}};
    throw TaskError(at, "YAML syntax: " + e.msg);
  }
}

NodePtr load_document(const std::string& path) {
  // Everything that is not a readable regular file of at most limits::kFileBytes is an
  // error naming the file, before a byte is read (/dev/zero, a FIFO, a directory).
  const SourceLocation at{path, 0, 0, {}};
  if (path.empty()) throw TaskError(at, "cannot open task file: the file name is empty");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw TaskError(at, "cannot open task file" +
                            (ec && ec != std::errc::no_such_file_or_directory ? ": " + ec.message() : ""));
  if (fs::is_directory(st)) throw TaskError(at, "cannot read task file: it is a directory");
  if (!fs::is_regular_file(st))
    throw TaskError(at, "cannot read task file: it is not a regular file (a device, FIFO or socket)");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw TaskError(at, "cannot read task file: " + ec.message());
  if (size > limits::kFileBytes)
    throw TaskError(at, "the file has " + std::to_string(size) + " bytes, more than the limit of " +
                            std::to_string(limits::kFileBytes) + " (2 MiB)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TaskError(at, "cannot open task file");
  std::string text(limits::kFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  return parse_document(text, path);  // a file that grew past the limit fails there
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
    out.append(text, i, open - i);
    out += it->second->scalar;
    if (out.size() > limits::kScalarBytes)
      throw TaskError(n.where, "the text spliced from template arguments exceeds the limit of " +
                                   std::to_string(limits::kScalarBytes) + " bytes");
    i = close + 1;
  }
  return out;
}

}  // namespace

NodePtr substitute(const NodePtr& body, const Arguments& args, const std::string& context, size_t& nodes) {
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
  if (++nodes > limits::kInstanceNodes)
    throw TaskError(n->where, "the template instances make more than " +
                                  std::to_string(limits::kInstanceNodes) + " nodes (the limit)");
  switch (n->kind) {
    case Node::Kind::Null: break;
    case Node::Kind::Scalar: n->scalar = substitute_text(*n, n->scalar, args); break;
    case Node::Kind::Sequence:
      for (auto& item : n->items) item = substitute(item, args, context, nodes);
      break;
    case Node::Kind::Map:
      for (auto& [k, v] : n->entries) {
        k = substitute(k, args, context, nodes);
        if (!k->is_scalar()) throw TaskError(k->where, "mapping keys must be scalars");
        v = substitute(v, args, context, nodes);
      }
      std::unordered_set<std::string> seen;
      for (const auto& [k, v] : n->entries)
        if (!seen.insert(k->scalar).second) throw TaskError(k->where, "duplicate key '" + k->scalar + "'");
      break;
  }
  return n;
}

}  // namespace tasc::taskc
