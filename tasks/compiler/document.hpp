// A task file as a located tree: every value knows the file, line and column it came
// from (and, for template bodies, which instantiation produced it), so that every
// error the compiler reports names the place the user has to fix.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace tasc::taskc {

/// The task compiler's input limits (docs/task-format.md, "Limits"). Each one exceeded is a
/// TaskError at the place that exceeds it; within them, loading and code generation take
/// time and memory linear in the input.
namespace limits {
inline constexpr std::size_t kFileBytes = 2u << 20;        // a task or template file: 2 MiB
inline constexpr int kYamlDepth = 64;                      // nested sequences / mappings
inline constexpr std::size_t kYamlNodes = 100000;          // nodes of one file, aliases expanded
inline constexpr std::size_t kInstanceNodes = 200000;      // nodes made by all template instances
inline constexpr std::size_t kScalarBytes = 1u << 20;      // one scalar after ${...} splicing: 1 MiB
inline constexpr std::size_t kExpressionBytes = 1u << 20;  // one expression: 1 MiB
inline constexpr int kExpressionDepth = 256;               // nested (), f(), ^ in one expression
}  // namespace limits

struct SourceLocation {
  std::string file;
  int line = 0;         // 1-based
  int column = 0;       // 1-based
  std::string context;  // e.g. "in template 'spring_contact' used as 'a' at rosta.yaml:31"
  std::string str() const;
};

/// `text` for an error message: itself up to 80 characters, else its start and "...".
std::string excerpt(const std::string& text);

/// The one error type of the task compiler: "file:line:col: error: message".
class TaskError : public std::runtime_error {
 public:
  TaskError(const SourceLocation& where, const std::string& message);
  const SourceLocation& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

class Node;
using NodePtr = std::shared_ptr<const Node>;

/// A YAML value: scalar, sequence or mapping (mapping keeps file order).
class Node {
 public:
  enum class Kind { Null, Scalar, Sequence, Map };

  Kind kind = Kind::Null;
  SourceLocation where;
  std::string scalar;                                // Kind::Scalar
  std::vector<NodePtr> items;                        // Kind::Sequence
  std::vector<std::pair<NodePtr, NodePtr>> entries;  // Kind::Map (key node, value node)

  bool is_null() const { return kind == Kind::Null; }
  bool is_scalar() const { return kind == Kind::Scalar; }
  bool is_sequence() const { return kind == Kind::Sequence; }
  bool is_map() const { return kind == Kind::Map; }
  const char* kind_name() const;

  /// Mapping lookup; nullptr when absent.
  NodePtr get(const std::string& key) const;
  /// Mapping lookup; TaskError naming `what` when absent.
  NodePtr require(const std::string& key, const std::string& what) const;

  // Typed access with clear errors ("expected a sequence for 'loops', found a scalar").
  const std::string& as_scalar(const std::string& what) const;
  double as_number(const std::string& what) const;
  bool as_bool(const std::string& what) const;
  void expect_map(const std::string& what) const;
  void expect_sequence(const std::string& what) const;
  /// Rejects keys outside `allowed` (catches typos such as 'handels').
  void expect_keys(const std::vector<std::string>& allowed, const std::string& what) const;
};

/// Parses a YAML file into a located tree. Throws TaskError on I/O or syntax errors.
NodePtr load_document(const std::string& path);
NodePtr parse_document(const std::string& text, const std::string& file_name);

/// Template arguments: a scalar that is exactly "${name}" is replaced by the argument's
/// whole subtree; "${name}" inside a longer scalar is replaced by the argument's text
/// (which must then be a scalar). Unknown "${...}" is an error at its location.
/// `nodes` counts the nodes made, across calls; more than limits::kInstanceNodes is an error.
using Arguments = std::map<std::string, NodePtr>;
NodePtr substitute(const NodePtr& body, const Arguments& args, const std::string& context,
                   std::size_t& nodes);

}  // namespace tasc::taskc
