#include <tasc/hal/canopen/eds.hpp>
#include <tasc/hal/config_error.hpp>
#include <tasc/hal/yaml_reader.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <set>

namespace tasc::hal::canopen {

const char* to_string(EdsAccess a) {
  switch (a) {
    case EdsAccess::ro: return "ro";
    case EdsAccess::wo: return "wo";
    case EdsAccess::rw: return "rw";
    case EdsAccess::rwr: return "rwr";
    case EdsAccess::rww: return "rww";
    case EdsAccess::constant: return "const";
  }
  return "?";
}

std::string data_type_name(std::uint16_t t) {
  switch (t) {
    case data_type::boolean: return "BOOLEAN";
    case data_type::integer8: return "INTEGER8";
    case data_type::integer16: return "INTEGER16";
    case data_type::integer24: return "INTEGER24";
    case data_type::integer32: return "INTEGER32";
    case data_type::integer64: return "INTEGER64";
    case data_type::unsigned8: return "UNSIGNED8";
    case data_type::unsigned16: return "UNSIGNED16";
    case data_type::unsigned24: return "UNSIGNED24";
    case data_type::unsigned32: return "UNSIGNED32";
    case data_type::unsigned64: return "UNSIGNED64";
    case data_type::real32: return "REAL32";
    case data_type::real64: return "REAL64";
    case data_type::visible_string: return "VISIBLE_STRING";
    case data_type::octet_string: return "OCTET_STRING";
    case data_type::unicode_string: return "UNICODE_STRING";
    case data_type::domain: return "DOMAIN";
    default: break;
  }
  char b[16];
  std::snprintf(b, sizeof b, "0x%04X", static_cast<unsigned>(t));
  return b;
}

int expedited_size(std::uint16_t t) {
  switch (t) {
    case data_type::boolean:
    case data_type::integer8:
    case data_type::unsigned8: return 1;
    case data_type::integer16:
    case data_type::unsigned16: return 2;
    case data_type::integer24:
    case data_type::unsigned24: return 3;
    case data_type::integer32:
    case data_type::unsigned32:
    case data_type::real32: return 4;
    default: return 0;
  }
}

bool is_signed(std::uint16_t t) {
  return t == data_type::integer8 || t == data_type::integer16 || t == data_type::integer24 ||
         t == data_type::integer32;
}

namespace {

std::string hex(unsigned v, int digits) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%0*X", digits, v);
  return b;
}

std::string upper(std::string_view s) {
  std::string o(s);
  for (auto& c : o) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return o;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

/// An unsigned integer literal: 0x hex, 0 octal or decimal, up to 2^63 - 1.
bool parse_literal(std::string_view s, std::int64_t& out) {
  if (s.empty()) return false;
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    s.remove_prefix(2);
  } else if (s.size() > 1 && s[0] == '0') {
    base = 8;
    s.remove_prefix(1);
  }
  std::uint64_t v = 0;
  for (const char c : s) {
    int d = -1;
    if (c >= '0' && c <= '9') d = c - '0';
    if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
    if (d < 0 || d >= base) return false;
    if (v >
        (static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) - static_cast<unsigned>(d)) /
            static_cast<unsigned>(base))
      return false;  // too large
    v = v * static_cast<unsigned>(base) + static_cast<unsigned>(d);
  }
  out = static_cast<std::int64_t>(v);
  return true;
}

struct Entry {
  std::string value;
  int line = 0;
};
struct Section {
  std::string name;  // as written
  int line = 0;
  std::map<std::string, Entry> keys;  // upper-case key
  const Entry* get(const char* k) const {
    const auto it = keys.find(k);
    return it == keys.end() ? nullptr : &it->second;
  }
};

class EdsParser {
 public:
  EdsParser(const std::string& source, int node_id) : source_(source), node_id_(node_id) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw ConfigError(source_ + ":" + std::to_string(line) + ": error: " + what);
  }

  void read_ini(std::string_view text) {
    Section* current = nullptr;
    int line = 0;
    std::size_t pos = 0;
    while (pos < text.size()) {
      ++line;
      std::size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      std::string_view l = text.substr(pos, end - pos);
      pos = end + 1;
      if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
      if (l.size() > 4096) fail(line, "line longer than 4096 characters");
      if (l.find('\0') != std::string_view::npos) fail(line, "a NUL byte: not a text file");
      l = trim(l);
      if (l.empty() || l.front() == ';') continue;
      if (l.front() == '[') {
        if (l.back() != ']') fail(line, "a section header must end with ']' (got '" + std::string(l) + "')");
        const std::string_view name = trim(l.substr(1, l.size() - 2));
        if (name.empty()) fail(line, "empty section name '[]'");
        const std::string u = upper(name);
        if (const auto it = sections_.find(u); it != sections_.end())
          fail(line, "section [" + std::string(name) + "] given twice (first at line " +
                         std::to_string(it->second.line) + ")");
        if (sections_.size() >= static_cast<std::size_t>(kMaxEdsObjects))
          fail(line, "more than " + std::to_string(kMaxEdsObjects) + " sections");
        current = &sections_[u];
        current->name = std::string(name);
        current->line = line;
        continue;
      }
      const std::size_t eq = l.find('=');
      if (eq == std::string_view::npos)
        fail(line, "expected '[section]', 'key=value' or a ';' comment (got '" + std::string(l) + "')");
      if (!current) fail(line, "'" + std::string(l) + "' before the first [section]");
      const std::string_view k = trim(l.substr(0, eq));
      if (k.empty()) fail(line, "a key is missing before '='");
      const std::string u = upper(k);
      if (const auto it = current->keys.find(u); it != current->keys.end())
        fail(line, "key '" + std::string(k) + "' given twice in [" + current->name + "] (first at line " +
                       std::to_string(it->second.line) + ")");
      current->keys[u] = {std::string(trim(l.substr(eq + 1))), line};
    }
  }

  const Section& need_section(const std::string& name) const {
    const auto it = sections_.find(upper(name));
    if (it == sections_.end()) fail(1, "missing section [" + name + "]");
    return it->second;
  }

  std::int64_t integer(const Entry& e, const std::string& what, std::int64_t lo, std::int64_t hi) const {
    std::int64_t v = 0;
    std::string why;
    if (!parse_eds_value(e.value, node_id_, v, why)) fail(e.line, what + ": " + why);
    if (v < lo || v > hi)
      fail(e.line, what + " " + e.value + " is not in " + std::to_string(lo) + ".." + std::to_string(hi));
    return v;
  }

  /// A value of the object's type: its bits sign- or zero-extended; REAL32 also as a decimal.
  std::int64_t typed_value(const Entry& e, const EdsObject& o, const char* key) const {
    const std::string what = std::string(key) + " of " + describe(o);
    if (o.data_type == data_type::real32) {
      std::int64_t bits = 0;
      std::string why;
      if (e.value.rfind("0x", 0) == 0 || e.value.rfind("0X", 0) == 0) {
        if (!parse_eds_value(e.value, node_id_, bits, why) || bits < 0 || bits > 0xFFFFFFFFLL)
          fail(e.line, what + ": '" + e.value + "' is not the 32 bits of a REAL32");
        return bits;
      }
      char* end = nullptr;
      const float f = std::strtof(e.value.c_str(), &end);
      if (end == e.value.c_str() || *end != '\0' || !std::isfinite(f))
        fail(e.line, what + ": '" + e.value + "' is not a finite REAL32");
      std::uint32_t u = 0;
      std::memcpy(&u, &f, sizeof u);
      return static_cast<std::int64_t>(u);
    }
    std::int64_t v = 0;
    std::string why;
    if (!parse_eds_value(e.value, node_id_, v, why)) fail(e.line, what + ": " + why);
    const int size = expedited_size(o.data_type);
    const int bits = size * 8;
    std::int64_t lo = 0, hi = (std::int64_t{1} << bits) - 1;
    if (o.data_type == data_type::boolean) hi = 1;
    if (is_signed(o.data_type)) {
      lo = -(std::int64_t{1} << (bits - 1));
      hi = (std::int64_t{1} << (bits - 1)) - 1;
      // A signed value may be written as its bits (0xFFFF for -1 of an INTEGER16).
      if (v > hi && v <= (std::int64_t{1} << bits) - 1 && e.value.find('x') != std::string::npos)
        v -= std::int64_t{1} << bits;
    }
    if (v < lo || v > hi)
      fail(e.line, what + ": " + e.value + " does not fit " + data_type_name(o.data_type) + " (" +
                       std::to_string(lo) + ".." + std::to_string(hi) + ")");
    return v;
  }

  static std::string describe(const EdsObject& o) {
    return "object " + hex(o.index, 4) + ":" + hex(o.subindex, 2).substr(2) + " '" + o.name + "'";
  }

  /// One VAR: the section of an object or of a sub-object.
  EdsObject var(const Section& s, std::uint16_t index, std::uint8_t sub, bool in_record) const {
    EdsObject o;
    o.index = index;
    o.subindex = sub;
    o.line = s.line;
    const Entry* n = s.get("PARAMETERNAME");
    if (!n || n->value.empty()) fail(s.line, "[" + s.name + "]: missing ParameterName");
    o.name = n->value;
    if (const Entry* t = s.get("OBJECTTYPE")) {
      o.object_type = static_cast<int>(integer(*t, "[" + s.name + "] ObjectType", 0, 0xFF));
      if (in_record && o.object_type != 7)
        fail(t->line, "[" + s.name + "]: a sub-object must be a VAR (ObjectType=0x7), got " + t->value);
    }
    const Entry* dt = s.get("DATATYPE");
    if (!dt) fail(s.line, "[" + s.name + "]: missing DataType");
    o.data_type = static_cast<std::uint16_t>(integer(*dt, "[" + s.name + "] DataType", 0, 0xFFFF));
    o.type_line = dt->line;
    const Entry* a = s.get("ACCESSTYPE");
    if (!a) fail(s.line, "[" + s.name + "]: missing AccessType (ro, wo, rw, rwr, rww or const)");
    const std::string acc = upper(a->value);
    bool known = false;
    for (const auto& [text, access] :
         {std::pair{"RO", EdsAccess::ro}, std::pair{"WO", EdsAccess::wo}, std::pair{"RW", EdsAccess::rw},
          std::pair{"RWR", EdsAccess::rwr}, std::pair{"RWW", EdsAccess::rww},
          std::pair{"CONST", EdsAccess::constant}})
      if (acc == text) o.access = access, known = true;
    if (!known)
      fail(a->line,
           "[" + s.name + "]: AccessType '" + a->value + "' is not one of ro, wo, rw, rwr, rww, const");
    o.access_line = a->line;
    if (const Entry* p = s.get("PDOMAPPING"))
      o.pdo_mapping = integer(*p, "[" + s.name + "] PDOMapping", 0, 1) == 1;
    if (expedited_size(o.data_type) == 0) return o;  // strings, domains, 64-bit: not evaluated
    const auto value = [&](const char* key, const char* label, bool& has, std::int64_t& v, int* line) {
      const Entry* e = s.get(key);
      if (!e || e->value.empty()) return;
      has = true;
      v = typed_value(*e, o, label);
      if (line) *line = e->line;
    };
    value("LOWLIMIT", "LowLimit", o.has_low, o.low, &o.low_line);
    value("HIGHLIMIT", "HighLimit", o.has_high, o.high, &o.high_line);
    value("DEFAULTVALUE", "DefaultValue", o.has_default, o.default_value, &o.default_line);
    value("PARAMETERVALUE", "ParameterValue", o.has_parameter, o.parameter_value, &o.parameter_line);
    if (o.has_low && o.has_high && !less_equal(o, o.low, o.high))
      fail(o.high_line,
           describe(o) + ": HighLimit is below LowLimit (line " + std::to_string(o.low_line) + ")");
    if (o.has_default) in_range(o, o.default_value, o.default_line, "DefaultValue");
    if (o.has_parameter) in_range(o, o.parameter_value, o.parameter_line, "ParameterValue");
    return o;
  }

  static bool less_equal(const EdsObject& o, std::int64_t a, std::int64_t b) {
    if (o.data_type != data_type::real32) return a <= b;
    float x = 0, y = 0;
    const auto ua = static_cast<std::uint32_t>(a), ub = static_cast<std::uint32_t>(b);
    std::memcpy(&x, &ua, sizeof x);
    std::memcpy(&y, &ub, sizeof y);
    return x <= y;
  }

  void in_range(const EdsObject& o, std::int64_t v, int line, const char* what) const {
    if (o.has_low && !less_equal(o, o.low, v))
      fail(line, describe(o) + ": " + what + " is below LowLimit (line " + std::to_string(o.low_line) + ")");
    if (o.has_high && !less_equal(o, v, o.high))
      fail(line,
           describe(o) + ": " + what + " is above HighLimit (line " + std::to_string(o.high_line) + ")");
  }

  void add(DeviceDescription& d, EdsObject o) {
    const auto k = DeviceDescription::key(o.index, o.subindex);
    d.objects_[k] = std::move(o);
  }

  /// An object of a list: its section (and its sub-objects' sections).
  void object(DeviceDescription& d, std::uint16_t index, int list_line) {
    char name[8];
    std::snprintf(name, sizeof name, "%04X", static_cast<unsigned>(index));
    const auto it = sections_.find(name);
    if (it == sections_.end())
      fail(list_line, "object " + hex(index, 4) + " is listed but has no section [" + name + "]");
    const Section& s = it->second;
    int type = 7;
    if (const Entry* t = s.get("OBJECTTYPE"))
      type = static_cast<int>(integer(*t, "[" + s.name + "] ObjectType", 0, 0xFF));
    if (type != 2 && type != 5 && type != 6 && type != 7 && type != 8 && type != 9)
      fail(
          s.get("OBJECTTYPE")->line,
          "[" + s.name + "]: ObjectType " + s.get("OBJECTTYPE")->value +
              " is not 0x2 (DOMAIN), 0x5 (DEFTYPE), 0x6 (DEFSTRUCT), 0x7 (VAR), 0x8 (ARRAY) or 0x9 (RECORD)");
    if (type == 7 || type == 2 || type == 5) {
      add(d, var(s, index, 0, false));
      return;
    }
    // ARRAY, RECORD, DEFSTRUCT: the sub-objects.
    if (!s.get("PARAMETERNAME")) fail(s.line, "[" + s.name + "]: missing ParameterName");
    if (const Entry* c = s.get("COMPACTSUBOBJ"); c && c->value != "0" && !c->value.empty()) {
      // CiA 306 compact form: sub 0 is the count (UNSIGNED8, ro), subs 1..N are alike.
      const auto n = static_cast<int>(integer(*c, "[" + s.name + "] CompactSubObj", 1, 254));
      EdsObject count;
      count.index = index;
      count.name = "Highest sub-index supported";
      count.data_type = data_type::unsigned8;
      count.line = count.access_line = count.type_line = s.line;
      count.has_default = true;
      count.default_value = n;
      add(d, count);
      for (int k = 1; k <= n; ++k) {
        EdsObject o = var(s, index, static_cast<std::uint8_t>(k), false);
        o.name += " " + std::to_string(k);
        add(d, o);
      }
      return;
    }
    const Entry* sn = s.get("SUBNUMBER");
    if (!sn) fail(s.line, "[" + s.name + "]: an ARRAY or RECORD needs SubNumber (or CompactSubObj)");
    const auto count = integer(*sn, "[" + s.name + "] SubNumber", 1, 255);
    const std::string prefix = std::string(name) + "SUB";
    int found = 0;
    for (auto sit = sections_.lower_bound(prefix); sit != sections_.end() && sit->first.rfind(prefix, 0) == 0;
         ++sit) {
      std::int64_t sub = 0;
      if (!parse_literal("0x" + sit->first.substr(prefix.size()), sub) || sub > 0xFF)
        fail(sit->second.line,
             "[" + sit->second.name + "]: the sub-index after 'sub' must be hexadecimal 0..FF");
      add(d, var(sit->second, index, static_cast<std::uint8_t>(sub), true));
      ++found;
    }
    if (found != count)
      fail(sn->line, "[" + s.name + "]: SubNumber=" + sn->value + " but " + std::to_string(found) +
                         " sub-object sections [" + name + "subN]");
  }

  /// The PDO mapping entries of the description refer to objects that can be mapped.
  void check_mappings(const DeviceDescription& d) const {
    for (const auto& [k, o] : d.objects()) {
      const bool map = (o.index >= 0x1600 && o.index <= 0x17FF) || (o.index >= 0x1A00 && o.index <= 0x1BFF);
      if (!map || o.subindex == 0) continue;
      for (const auto& [has, v, line] : {std::tuple{o.has_default, o.default_value, o.default_line},
                                         std::tuple{o.has_parameter, o.parameter_value, o.parameter_line}}) {
        if (!has || v == 0) continue;
        const auto e = static_cast<std::uint32_t>(v);
        const auto idx = static_cast<std::uint16_t>(e >> 16);
        const auto sub = static_cast<std::uint8_t>(e >> 8);
        const int bits = static_cast<int>(e & 0xFF);
        const std::string what = describe(o) + ": maps " + hex(idx, 4) + ":" + hex(sub, 2).substr(2);
        if (idx >= 0x0001 && idx <= 0x0007) continue;  // a dummy entry (a gap of a basic type)
        if (idx >= 0x1000 && idx <= 0x1FFF)
          fail(line, what + ", a communication object (" + (idx == o.index ? "itself" : "PDO parameters") +
                         "): a PDO maps application objects (0x2000..0xFFFF)");
        const EdsObject* t = d.find(idx, sub);
        if (!t) fail(line, what + ", which is not in the description");
        if (!t->pdo_mapping)
          fail(line, what + " '" + t->name + "', which is not mappable (PDOMapping=0 at line " +
                         std::to_string(t->line) + ")");
        if (bits != expedited_size(t->data_type) * 8)
          fail(line,
               what + " with " + std::to_string(bits) + " bits, but it is " + data_type_name(t->data_type));
      }
    }
  }

  DeviceDescription parse(std::string_view text) {
    read_ini(text);
    DeviceDescription d;
    d.source = source_;
    if (const auto it = sections_.find("DEVICECOMISSIONING"); it != sections_.end()) {
      d.dcf = true;
      if (const Entry* n = it->second.get("NODEID")) {
        std::int64_t id = 0;
        std::string why;
        if (!parse_literal(std::string(trim(n->value)), id) || id < 1 || id > 127)
          fail(n->line, "[DeviceComissioning] NodeID '" + n->value + "' is not a node id 1..127");
        if (node_id_ != 0 && id != node_id_)
          fail(n->line, "[DeviceComissioning] NodeID " + std::to_string(id) +
                            ", but the configuration's node_id is " + std::to_string(node_id_));
        node_id_ = static_cast<int>(id);
      }
    }
    d.node_id = node_id_;
    const Section& info = need_section("DeviceInfo");
    if (const Entry* v = info.get("VENDORNAME")) d.vendor_name = v->value;
    if (const Entry* v = info.get("PRODUCTNAME")) d.product_name = v->value;
    need_section("MandatoryObjects");
    std::map<std::uint16_t, int> listed;  // index -> line of its list entry
    for (const char* list : {"MandatoryObjects", "OptionalObjects", "ManufacturerObjects"}) {
      const auto it = sections_.find(upper(list));
      if (it == sections_.end()) continue;
      const Section& s = it->second;
      const Entry* n = s.get("SUPPORTEDOBJECTS");
      if (!n) fail(s.line, "[" + std::string(list) + "]: missing SupportedObjects");
      const auto count = integer(*n, "[" + std::string(list) + "] SupportedObjects", 0, 0xFFFF);
      if (static_cast<int>(s.keys.size()) - 1 != count)
        fail(n->line, "[" + std::string(list) + "]: SupportedObjects=" + n->value + " but " +
                          std::to_string(s.keys.size() - 1) + " entries");
      for (std::int64_t k = 1; k <= count; ++k) {
        const Entry* e = s.get(std::to_string(k).c_str());
        if (!e)
          fail(s.line, "[" + std::string(list) + "]: entry " + std::to_string(k) +
                           " missing (entries are 1.." + std::to_string(count) + ")");
        const auto idx =
            static_cast<std::uint16_t>(integer(*e, "[" + std::string(list) + "] entry", 1, 0xFFFF));
        if (const auto [it2, fresh] = listed.emplace(idx, e->line); !fresh)
          fail(e->line,
               "object " + hex(idx, 4) + " listed twice (first at line " + std::to_string(it2->second) + ")");
        object(d, idx, e->line);
      }
    }
    // Object sections no list names (a typo in an index, or a forgotten list entry).
    for (const auto& [u, s] : sections_) {
      std::int64_t idx = 0;
      const std::string head = u.substr(0, 4);
      const bool object_name = u.size() == 4 || (u.size() > 7 && u.compare(4, 3, "SUB") == 0);
      if (!object_name || !parse_literal("0x" + head, idx)) continue;
      if (!listed.count(static_cast<std::uint16_t>(idx)))
        fail(s.line, "section [" + s.name + "] is an object that no object list names");
    }
    check_mappings(d);
    return d;
  }

 private:
  std::string source_;
  int node_id_;
  std::map<std::string, Section> sections_;
};

}  // namespace

bool parse_eds_value(std::string_view text, int node_id, std::int64_t& out, std::string& why) {
  std::string_view s = trim(text);
  if (s.empty()) {
    why = "an empty value";
    return false;
  }
  if (s.front() == '-') {  // a negative literal (no sum)
    std::int64_t v = 0;
    if (!parse_literal(trim(s.substr(1)), v)) {
      why = "'" + std::string(s) + "' is not a number (decimal, 0x hexadecimal, 0 octal, $NODEID+n)";
      return false;
    }
    out = -v;
    return true;
  }
  std::int64_t sum = 0;
  int node_terms = 0;
  std::size_t start = 0;
  // Terms joined by '+': at most one $NODEID, the others literals (CiA 306 4.6.2).
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i < s.size() && s[i] != '+') continue;
    const std::string_view term = trim(s.substr(start, i - start));
    start = i + 1;
    if (term.empty()) {
      why = "'" + std::string(s) + "' has an empty term around '+'";
      return false;
    }
    if (upper(term) == "$NODEID") {
      if (++node_terms > 1) {
        why = "'" + std::string(s) + "' names $NODEID more than once";
        return false;
      }
      if (node_id < 1 || node_id > 127) {
        why = "'" + std::string(s) + "' uses $NODEID, but no node id is known";
        return false;
      }
      sum += node_id;
      continue;
    }
    std::int64_t v = 0;
    if (!parse_literal(term, v)) {
      why = "'" + std::string(term) + "' is not a number (decimal, 0x hexadecimal, 0 octal, $NODEID+n)";
      return false;
    }
    if (v > (std::int64_t{1} << 62) || sum > (std::int64_t{1} << 62)) {
      why = "'" + std::string(s) + "' is too large";
      return false;
    }
    sum += v;
  }
  out = sum;
  return true;
}

const EdsObject* DeviceDescription::find(std::uint16_t index, std::uint8_t subindex) const {
  const auto it = objects_.find(key(index, subindex));
  return it == objects_.end() ? nullptr : &it->second;
}

std::string DeviceDescription::check_write(std::uint16_t index, std::uint8_t subindex, std::int64_t value,
                                           int size) const {
  char id[16];
  std::snprintf(id, sizeof id, "0x%04X:%02X", static_cast<unsigned>(index), static_cast<unsigned>(subindex));
  const EdsObject* o = find(index, subindex);
  if (!o) return source + ": object " + id + " is not in the description";
  const std::string head = source + ":";
  const std::string what = std::string("object ") + id + " '" + o->name + "'";
  if (!writable(o->access))
    return head + std::to_string(o->access_line) + ": " + what + " is AccessType=" + to_string(o->access) +
           " (not writable)";
  const int bytes = expedited_size(o->data_type);
  if (bytes == 0)
    return head + std::to_string(o->type_line) + ": " + what + " is " + data_type_name(o->data_type) +
           ", which tasc does not write (expedited SDO: numeric types of 1..4 bytes)";
  if (size != bytes)
    return head + std::to_string(o->type_line) + ": " + what + " is " + data_type_name(o->data_type) + " (" +
           std::to_string(bytes) + " bytes), the write has " + std::to_string(size);
  const int bits = bytes * 8;
  std::int64_t lo = 0, hi = (std::int64_t{1} << bits) - 1;
  if (o->data_type == data_type::boolean) hi = 1;
  if (is_signed(o->data_type)) {
    lo = -(std::int64_t{1} << (bits - 1));
    hi = (std::int64_t{1} << (bits - 1)) - 1;
  }
  if (value < lo || value > hi)
    return head + std::to_string(o->type_line) + ": " + what + ": " + std::to_string(value) +
           " does not fit " + data_type_name(o->data_type) + " (" + std::to_string(lo) + ".." +
           std::to_string(hi) + ")";
  const auto as_float = [](std::int64_t v) {
    float f = 0;
    const auto u = static_cast<std::uint32_t>(v);
    std::memcpy(&f, &u, sizeof f);
    return static_cast<double>(f);
  };
  const bool real = o->data_type == data_type::real32;
  const auto show = [&](std::int64_t v) {
    if (!real) return std::to_string(v);
    char b[32];
    std::snprintf(b, sizeof b, "%g", as_float(v));
    return std::string(b);
  };
  const auto below = [&](std::int64_t a, std::int64_t b) { return real ? as_float(a) < as_float(b) : a < b; };
  if (real && !std::isfinite(as_float(value)))
    return head + std::to_string(o->type_line) + ": " + what + ": not finite";
  if (o->has_low && below(value, o->low))
    return head + std::to_string(o->low_line) + ": " + what + ": " + show(value) + " is below LowLimit " +
           show(o->low);
  if (o->has_high && below(o->high, value))
    return head + std::to_string(o->high_line) + ": " + what + ": " + show(value) + " is above HighLimit " +
           show(o->high);
  return "";
}

std::vector<const EdsObject*> DeviceDescription::configuration_writes() const {
  std::vector<const EdsObject*> out;
  for (const auto& [k, o] : objects_)
    if (o.has_parameter && writable(o.access) && expedited_size(o.data_type) > 0) out.push_back(&o);
  return out;
}

DeviceDescription parse_device_description(std::string_view text, const std::string& source, int node_id) {
  return EdsParser(source, node_id).parse(text);
}

std::shared_ptr<const DeviceDescription> load_device_description(const std::string& path, int node_id) {
  return std::make_shared<const DeviceDescription>(parse_device_description(
      yaml::read_file(path, "device description (EDS/DCF)", kMaxEdsFileBytes), path, node_id));
}

}  // namespace tasc::hal::canopen
