#include <tasc/hal/yaml_reader.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <set>
#include <sstream>

namespace tasc::hal::yaml {

std::string read_file(const std::string& path, const std::string& what, std::size_t max_bytes) {
  const auto fail = [&](const std::string& why) {
    throw ConfigError(path + ": error: cannot read the " + what + ": " + why);
  };
  // O_NONBLOCK: opening a FIFO without a writer must not wait; a regular file ignores it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) fail(std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(std::strerror(errno));
  if (S_ISDIR(st.st_mode)) fail("it is a directory");
  if (!S_ISREG(st.st_mode)) fail("not a regular file (a device, FIFO or socket)");
  const std::string limit = std::to_string(max_bytes) + " bytes";
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    fail(std::to_string(st.st_size) + " bytes, more than the limit of " + limit);
  std::string text;
  char buf[65536];
  for (;;) {  // the size may change while we read: never more than the limit
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail(std::strerror(errno));
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > max_bytes) fail("more than the limit of " + limit);
    text.append(buf, static_cast<std::size_t>(n));
  }
  return text;
}

YAML::Node Reader::load(std::string_view text) const {
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_ + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": error: " + e.msg);
  }
}

void Reader::throw_yaml(const YAML::Exception& e) const {
  std::ostringstream s;
  s << source_ << ':' << (e.mark.is_null() ? 1 : e.mark.line + 1) << ':'
    << (e.mark.is_null() ? 1 : e.mark.column + 1) << ": error: ";
  if (!field_.empty()) s << "field '" << full(field_) << "': ";
  s << e.msg;
  throw ConfigError(s.str());
}

std::string Reader::where(const YAML::Node& n) const {
  const YAML::Mark m = n.Mark();
  return source_ + ':' + std::to_string(m.line + 1) + ':' + std::to_string(m.column + 1);
}

void Reader::fail(const YAML::Node& n, const std::string& field, const std::string& what) const {
  std::ostringstream s;
  s << where(n) << ": error: field '" << full(field) << "': " << what;
  if (n.IsScalar()) s << " (value '" << n.Scalar() << "')";
  throw ConfigError(s.str());
}

std::string Reader::key(const YAML::Node& k, const std::string& field) const {
  if (!k.IsScalar()) {
    const char* what = k.IsSequence() ? "a list" : k.IsMap() ? "a mapping" : "empty";
    const std::string f = full(field);
    throw ConfigError(where(k) +
                      ": error: " + (f.empty() ? std::string("a key") : "a key in field '" + f + "'") +
                      " is " + what + ", expected a name");
  }
  return k.Scalar();
}

void Reader::require_map(const YAML::Node& n, const std::string& field,
                         std::initializer_list<std::string_view> known) {
  require_map(n, field, std::vector<std::string_view>(known));
}

void Reader::require_map(const YAML::Node& n, const std::string& field,
                         const std::vector<std::string_view>& known) {
  field_ = field;
  if (!n.IsMap()) fail(n, field, "expected a mapping");
  std::set<std::string> seen;
  for (const auto& kv : n) {
    const std::string name = key(kv.first, field);
    bool ok = false;
    for (auto k : known) ok = ok || k == name;
    if (!ok) {
      std::string list;
      for (auto k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(kv.first, join(field, name), "unknown field (known: " + list + ")");
    }
    if (!seen.insert(name).second) fail(kv.first, join(field, name), "given twice");
  }
}

long long Reader::integer(const YAML::Node& n, const std::string& field, long long lo, long long hi) {
  field_ = field;
  if (!n.IsScalar()) fail(n, field, "expected an integer");
  const std::string& s = n.Scalar();
  long long v = 0;
  int base = 10;
  std::size_t at = 0;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) base = 16, at = 2;
  const auto r = std::from_chars(s.data() + at, s.data() + s.size(), v, base);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) fail(n, field, "not an integer");
  if (v < lo || v > hi) fail(n, field, "out of range " + std::to_string(lo) + ".." + std::to_string(hi));
  return v;
}

std::uint64_t Reader::unsigned_integer(const YAML::Node& n, const std::string& field) {
  field_ = field;
  if (!n.IsScalar()) fail(n, field, "expected an unsigned integer");
  const std::string& s = n.Scalar();
  std::uint64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, 10);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    fail(n, field, "not an unsigned integer in 0..18446744073709551615");
  return v;
}

double Reader::number(const YAML::Node& n, const std::string& field, double lo, double hi, bool open_lo,
                      const char* unit) {
  field_ = field;
  if (!n.IsScalar()) fail(n, field, "expected a number");
  const std::string& s = n.Scalar();
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
    fail(n, field, "not a finite number");
  if ((open_lo ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
    std::ostringstream b;
    b << "out of range " << (open_lo ? "(" : "[") << lo << ", " << hi << "]";
    if (*unit) b << ' ' << unit;
    fail(n, field, b.str());
  }
  return v;
}

bool Reader::boolean(const YAML::Node& n, const std::string& field) {
  field_ = field;
  if (n.IsScalar() && n.Scalar() == "true") return true;
  if (n.IsScalar() && n.Scalar() == "false") return false;
  fail(n, field, "expected true or false");
}

std::string Reader::text(const YAML::Node& n, const std::string& field) {
  field_ = field;
  if (!n.IsScalar() || n.Scalar().empty()) fail(n, field, "expected a non-empty string");
  return n.Scalar();
}

std::string Reader::name(const YAML::Node& n, const std::string& field) {
  std::string s = text(n, field);
  for (const char ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.' || ch == '-' || ch == '[' ||
          ch == ']'))
      fail(n, field, "not a name (letters, digits, '_', '.', '-', '[', ']')");
  return s;
}

}  // namespace tasc::hal::yaml
