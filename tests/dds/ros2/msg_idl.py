#!/usr/bin/python3
"""ROS 2 .msg files against a DDS IDL, as rmw_cyclonedds puts them on the wire; and .msg to IDL.

usage:
  msg_idl.py check IDL --package DIR [--package DIR ...] [--dep DIR ...]
      Every struct of IDL in a module <pkg>::msg::dds_ must be the .msg <pkg>/msg/<Name>.msg of a
      --package or --dep directory, field by field (names, types, order, bounds), final; every
      .msg of a --package must be in the IDL; every module constant of the IDL must be a constant
      of the same type and value in the .msg files that define it. A --package's CMakeLists.txt
      must list exactly its msg/*.msg in rosidl_generate_interfaces, its package.xml must name it
      and depend on every other package its messages use. Exit 0 and "OK ..." when they agree,
      1 and one line per difference ("DRIFT: ...") when not.
  msg_idl.py idl --package DIR [--package DIR ...] TYPE [TYPE ...] -o OUT
      Writes the IDL rmw_cyclonedds' types have for pkg/msg/Name TYPEs and the types they use
      (module pkg { module msg { module dds_ { @final struct Name_ {...}; }; }; };).

The mapping (the ROS 2 design article "Interface definition using .msg / .srv / .action files",
and the legacy "Mapping between ROS interface types and DDS IDL types"):
  bool -> boolean, byte -> octet, char -> char, int8/uint8 -> octet (IDL 4 int8/uint8 accepted:
  the same one byte on the wire), int16 -> short, uint16 -> unsigned short, int32 -> long,
  uint32 -> unsigned long, int64 -> long long, uint64 -> unsigned long long, float32 -> float,
  float64 -> double, string -> string, string<=N -> string<N>, wstring -> wstring,
  T[] -> sequence<T>, T[<=N] -> sequence<T, N>, T[N] -> T name[N],
  pkg/Name (or Name of the same package, Header = std_msgs/Header) -> pkg::msg::dds_::Name_.
"""
import os
import re
import sys

# .msg primitive -> the IDL spellings with the same CDR encoding, the first one canonical.
PRIMITIVES = {
    "bool": ("boolean",),
    "byte": ("octet",),
    "char": ("char", "uint8", "octet"),
    "int8": ("octet", "int8"),
    "uint8": ("octet", "uint8"),
    "int16": ("short", "int16"),
    "uint16": ("unsigned short", "uint16"),
    "int32": ("long", "int32"),
    "uint32": ("unsigned long", "uint32"),
    "int64": ("long long", "int64"),
    "uint64": ("unsigned long long", "uint64"),
    "float32": ("float",),
    "float64": ("double",),
    "string": ("string",),
    "wstring": ("wstring",),
}
NAME = re.compile(r"^[a-z][a-z0-9_]*$")
CONST_NAME = re.compile(r"^[A-Z][A-Z0-9_]*$")
TYPE_NAME = re.compile(r"^[A-Z][A-Za-z0-9]*$")


class Error(Exception):
    pass


class FieldType:
    """A field's type: base, string bound, array kind (None, 'seq', 'array') and its bound."""

    def __init__(self, base, string_bound=None, array=None, array_bound=None):
        self.base, self.string_bound, self.array, self.array_bound = base, string_bound, array, array_bound


# ----- .msg ----------------------------------------------------------------------------------------
class MsgType(FieldType):
    """base: a primitive, or 'pkg/Name'."""

    def __str__(self):
        s = self.base + ("<=%d" % self.string_bound if self.string_bound is not None else "")
        if self.array == "seq":
            s += "[<=%d]" % self.array_bound if self.array_bound is not None else "[]"
        elif self.array == "array":
            s += "[%d]" % self.array_bound
        return s


def parse_msg_type(text, pkg, where):
    m = re.fullmatch(r"([A-Za-z0-9_/]+)(?:<=(\d+))?(?:\[(<=)?(\d*)\])?", text)
    if not m:
        raise Error("%s: '%s' is not a type" % (where, text))
    base, sbound, le, n = m.group(1), m.group(2), m.group(3), m.group(4)
    if sbound is not None and base not in ("string", "wstring"):
        raise Error("%s: '%s': only strings have a <=N bound" % (where, text))
    if base not in PRIMITIVES:
        if base == "Header":
            base = "std_msgs/Header"
        elif "/" not in base:
            base = pkg + "/" + base
        parts = base.split("/")
        if len(parts) == 3 and parts[1] == "msg":
            parts = [parts[0], parts[2]]
        if len(parts) != 2 or not TYPE_NAME.match(parts[1]):
            raise Error("%s: '%s' is not a message type" % (where, text))
        base = "/".join(parts)
    array = array_bound = None
    if "[" in text:
        if le:
            if not n:
                raise Error("%s: '%s': [<=] needs a bound" % (where, text))
            array, array_bound = "seq", int(n)
        elif n:
            array, array_bound = "array", int(n)
        else:
            array = "seq"
    return MsgType(base, int(sbound) if sbound is not None else None, array, array_bound)


def strip_comment(line):
    i = line.find("#")
    return (line if i < 0 else line[:i]).strip()


def parse_msg(path, pkg):
    """(fields [(name, MsgType)], constants {name: (type, value)}) of one .msg file."""
    name = os.path.splitext(os.path.basename(path))[0]
    if not TYPE_NAME.match(name):
        raise Error("%s: '%s' is not a message name (CamelCase)" % (path, name))
    fields, constants = [], {}
    with open(path) as f:
        for n, raw in enumerate(f, 1):
            where = "%s:%d" % (path, n)
            line = strip_comment(raw)
            if not line:
                continue
            m = re.fullmatch(r"(\S+)\s+([A-Za-z0-9_]+)\s*=\s*(\S.*)", line)
            if m:  # a constant
                t, cname, value = m.groups()
                if t not in PRIMITIVES or t in ("string", "wstring"):
                    raise Error("%s: constant %s: type '%s' (a numeric primitive or bool expected)" % (where, cname, t))
                if not CONST_NAME.match(cname):
                    raise Error("%s: constant '%s' is not UPPER_CASE" % (where, cname))
                constants[cname] = (t, value.strip())
                continue
            parts = line.split()
            if len(parts) not in (2, 3):
                raise Error("%s: '%s' is neither a field nor a constant" % (where, line))
            t, fname = parts[0], parts[1]
            if not NAME.match(fname) or "__" in fname or fname.endswith("_"):
                raise Error("%s: field '%s' is not a ROS 2 field name (lower_case)" % (where, fname))
            if len(parts) == 3:
                raise Error("%s: field %s has a default value; the IDL has none" % (where, fname))
            if any(fname == f for f, _ in fields):
                raise Error("%s: field '%s' twice" % (where, fname))
            fields.append((fname, parse_msg_type(t, pkg, where)))
    return fields, constants


def package_name(directory):
    path = os.path.join(directory, "package.xml")
    with open(path) as f:
        m = re.search(r"<name>\s*([^<\s]+)\s*</name>", f.read())
    if not m:
        raise Error("%s: no <name>" % path)
    return m.group(1)


def load_package(directory):
    """{ 'pkg/Name': (fields, constants, path) } of a package directory (package.xml, msg/)."""
    pkg = package_name(directory)
    msgs = {}
    msg_dir = os.path.join(directory, "msg")
    for fn in sorted(os.listdir(msg_dir)):
        if fn.endswith(".msg"):
            path = os.path.join(msg_dir, fn)
            fields, constants = parse_msg(path, pkg)
            msgs["%s/%s" % (pkg, fn[:-4])] = (fields, constants, path)
    return pkg, msgs


# ----- IDL -----------------------------------------------------------------------------------------
def idl_tokens(text, path):
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    out = []
    for n, line in enumerate(text.splitlines(), 1):
        line = line.split("//", 1)[0]
        if line.strip().startswith("#"):
            raise Error("%s:%d: preprocessor directive '%s' (a self-contained IDL expected)" % (path, n, line.strip()))
        for tok in re.findall(r"::|[A-Za-z_][A-Za-z0-9_]*|-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|\S", line):
            out.append((tok, n))
    return out


class IdlType(FieldType):
    """base: an IDL base type ('unsigned long long'), or a scoped struct name."""

    def __str__(self):
        b = self.base + ("<%d>" % self.string_bound if self.string_bound is not None else "")
        if self.array == "seq":
            return "sequence<%s%s>" % (b, ", %d" % self.array_bound if self.array_bound is not None else "")
        if self.array == "array":
            return "%s[%d]" % (b, self.array_bound)
        return b


class IdlParser:
    SIMPLE = ("boolean", "octet", "char", "wchar", "short", "long", "float", "double", "string", "wstring",
              "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64")

    def __init__(self, path):
        self.path = path
        with open(path) as f:
            self.toks = idl_tokens(f.read(), path)
        self.i = 0
        self.structs = {}  # 'a::b::C' -> {'fields': [(name, IdlType)], 'extensibility': ..., 'line': n}
        self.constants = {}  # 'a::b::NAME' -> (type, value, line)

    def peek(self, k=0):
        return self.toks[self.i + k][0] if self.i + k < len(self.toks) else None

    def line(self):
        return self.toks[min(self.i, len(self.toks) - 1)][1] if self.toks else 0

    def take(self, expect=None):
        if self.i >= len(self.toks):
            raise Error("%s: unexpected end of file" % self.path)
        tok, n = self.toks[self.i]
        if expect is not None and tok != expect:
            raise Error("%s:%d: '%s' expected, '%s' found" % (self.path, n, expect, tok))
        self.i += 1
        return tok

    def scoped_name(self):
        name = self.take()
        while self.peek() == "::":
            self.take()
            name += "::" + self.take()
        return name

    def type_spec(self, scope):
        t = self.peek()
        if t == "sequence":
            self.take()
            self.take("<")
            inner = self.type_spec(scope)
            bound = None
            if self.peek() == ",":
                self.take()
                bound = int(self.take())
            self.take(">")
            if inner.array:
                raise Error("%s:%d: a sequence of sequences or arrays has no .msg form" % (self.path, self.line()))
            return IdlType(inner.base, inner.string_bound, "seq", bound)
        if t == "unsigned":
            self.take()
            words = ["unsigned", self.take()]
            if words[1] == "long" and self.peek() == "long":
                words.append(self.take())
            return IdlType(" ".join(words))
        if t == "long" and self.peek(1) == "long":
            self.take(), self.take()
            return IdlType("long long")
        if t in ("string", "wstring"):
            self.take()
            bound = None
            if self.peek() == "<":
                self.take()
                bound = int(self.take())
                self.take(">")
            return IdlType(t, bound)
        if t in self.SIMPLE:
            self.take()
            return IdlType(t)
        name = self.scoped_name()
        return IdlType(self.resolve(name, scope))

    def resolve(self, name, scope):
        if name.startswith("::"):
            return name[2:]
        for k in range(len(scope), -1, -1):
            cand = "::".join(scope[:k] + [name])
            if cand in self.structs:
                return cand
        raise Error("%s:%d: type '%s' is not declared before its use" % (self.path, self.line(), name))

    def annotations(self):
        ext = None
        while self.peek() == "@":
            self.take()
            a = self.take()
            if self.peek() == "(":
                depth = 0
                while True:
                    t = self.take()
                    depth += t == "("
                    depth -= t == ")"
                    if depth == 0:
                        break
            if a in ("final", "appendable", "mutable"):
                ext = a
            elif a == "extensibility":
                raise Error("%s:%d: write @final / @appendable / @mutable" % (self.path, self.line()))
        return ext

    def parse(self, scope=None):
        scope = scope or []
        while self.i < len(self.toks):
            if self.peek() == "}":
                return
            ext = self.annotations()
            kw = self.take()
            if kw == "module":
                name = self.take()
                self.take("{")
                self.parse(scope + [name])
                self.take("}")
                self.take(";")
            elif kw == "struct":
                line = self.line()
                name = self.take()
                self.take("{")
                fields = []
                while self.peek() != "}":
                    self.annotations()
                    t = self.type_spec(scope)
                    while True:
                        fname = self.take()
                        ft = IdlType(t.base, t.string_bound, t.array, t.array_bound)
                        if self.peek() == "[":
                            self.take()
                            n = int(self.take())
                            self.take("]")
                            if t.array:
                                raise Error("%s:%d: an array of sequences has no .msg form" % (self.path, self.line()))
                            ft.array, ft.array_bound = "array", n
                        fields.append((fname, ft))
                        if self.peek() == ",":
                            self.take()
                            continue
                        self.take(";")
                        break
                self.take("}")
                self.take(";")
                self.structs["::".join(scope + [name])] = {"fields": fields, "extensibility": ext, "line": line}
            elif kw == "const":
                line = self.line()
                t = self.type_spec(scope)
                name = self.take()
                self.take("=")
                value = []
                while self.peek() != ";":
                    value.append(self.take())
                self.take(";")
                self.constants["::".join(scope + [name])] = (str(t), " ".join(value), line)
            else:
                raise Error("%s:%d: '%s' is not handled here (module, struct, const)" % (self.path, self.line(), kw))


def parse_idl(path):
    p = IdlParser(path)
    p.parse()
    if p.i != len(p.toks):
        raise Error("%s:%d: unexpected '%s'" % (p.path, p.line(), p.peek()))
    return p.structs, p.constants


# ----- the mapping ---------------------------------------------------------------------------------
def dds_name(msg_type):
    pkg, name = msg_type.split("/")
    return "%s::msg::dds_::%s_" % (pkg, name)


def ros_name(struct):
    parts = struct.split("::")
    if len(parts) == 4 and parts[1] == "msg" and parts[2] == "dds_" and parts[3].endswith("_"):
        return "%s/%s" % (parts[0], parts[3][:-1])
    return None


def expected_idl(t):
    """The IDL spellings of a .msg type: (list of base spellings, IdlType template)."""
    if t.base in PRIMITIVES:
        bases = PRIMITIVES[t.base]
    else:
        bases = (dds_name(t.base),)
    return bases, IdlType(bases[0], t.string_bound, t.array, t.array_bound)


def compare(msg_type, fields, struct, idl_path, msg_path):
    diffs = []
    idl_fields = struct["fields"]
    where = "%s (%s) vs %s (%s:%d)" % (msg_type, msg_path, dds_name(msg_type), idl_path, struct["line"])
    for k in range(max(len(fields), len(idl_fields))):
        if k >= len(fields):
            diffs.append("%s: IDL field %d '%s %s' is not in the .msg" % (where, k, idl_fields[k][1], idl_fields[k][0]))
            continue
        if k >= len(idl_fields):
            diffs.append("%s: .msg field %d '%s %s' is not in the IDL" % (where, k, fields[k][1], fields[k][0]))
            continue
        (mname, mt), (iname, it) = fields[k], idl_fields[k]
        if mname != iname:
            diffs.append("%s: field %d is '%s' in the .msg, '%s' in the IDL" % (where, k, mname, iname))
        bases, exp = expected_idl(mt)
        if (it.base not in bases or it.string_bound != mt.string_bound or it.array != mt.array
                or it.array_bound != mt.array_bound):
            diffs.append("%s: field '%s': .msg '%s' is IDL '%s', the IDL has '%s'" % (where, mname, mt, exp, it))
    if struct["extensibility"] not in (None, "final"):
        diffs.append("%s: @%s; rmw_cyclonedds' types are @final (plain CDR)" % (where, struct["extensibility"]))
    return diffs


def check_package_build(directory, pkg, msgs):
    diffs = []
    cm = os.path.join(directory, "CMakeLists.txt")
    with open(cm) as f:
        text = re.sub(r"#[^\n]*", "", f.read())
    m = re.search(r"rosidl_generate_interfaces\s*\(\s*(\S+)(.*?)\)", text, re.S)
    if not m:
        return ["%s: no rosidl_generate_interfaces(...)" % cm]
    listed = re.findall(r'"?(msg/[A-Za-z0-9_]+\.msg)"?', m.group(2))
    files = sorted("msg/" + os.path.basename(v[2]) for v in msgs.values())
    for f in files:
        if f not in listed:
            diffs.append("%s: %s is not in rosidl_generate_interfaces (it would not be generated)" % (cm, f))
    for f in listed:
        if f not in files:
            diffs.append("%s: rosidl_generate_interfaces lists %s, which does not exist" % (cm, f))
    used = sorted({t.base.split("/")[0] for fields, _, _ in msgs.values() for _, t in fields
                   if t.base not in PRIMITIVES and not t.base.startswith(pkg + "/")})
    deps = re.search(r"DEPENDENCIES([^)]*)", m.group(2))
    deps = deps.group(1).split() if deps else []
    with open(os.path.join(directory, "package.xml")) as f:
        xml = f.read()
    for u in used:
        if u not in deps:
            diffs.append("%s: messages use %s; rosidl_generate_interfaces has no DEPENDENCIES %s" % (cm, u, u))
        if not re.search(r"<(depend|build_depend)>\s*%s\s*<" % re.escape(u), xml):
            diffs.append("%s/package.xml: messages use %s; no <depend>%s</depend>" % (directory, u, u))
    if "rosidl_interface_packages" not in xml:
        diffs.append("%s/package.xml: not <member_of_group>rosidl_interface_packages</member_of_group>" % directory)
    return diffs


def check(idl_path, packages, deps):
    structs, constants = parse_idl(idl_path)
    msgs, own = {}, set()
    diffs = []
    for d in packages + deps:
        pkg, m = load_package(d)
        msgs.update(m)
        if d in packages:
            own.update(m)
            diffs += check_package_build(d, pkg, m)
    for struct, s in structs.items():
        rn = ros_name(struct)
        if rn is None:
            diffs.append("%s:%d: struct %s is not named <pkg>::msg::dds_::<Name>_ (the type name rmw_cyclonedds "
                         "gives a ROS 2 message)" % (idl_path, s["line"], struct))
        elif rn not in msgs:
            diffs.append("%s:%d: struct %s has no .msg %s" % (idl_path, s["line"], struct, rn))
        else:
            diffs += compare(rn, msgs[rn][0], s, idl_path, msgs[rn][2])
    for rn in sorted(own):
        if dds_name(rn) not in structs:
            diffs.append("%s (%s): the IDL has no struct %s" % (rn, msgs[rn][2], dds_name(rn)))
    # The IDL's module constants: defined alike in the .msg files that have them, and none missing.
    by_name = {}
    for rn, (_, consts, path) in msgs.items():
        for cname, (ct, cv) in consts.items():
            by_name.setdefault(cname, []).append((rn, path, ct, cv))
    idl_const_names = {}
    for full, (ct, cv, line) in constants.items():
        cname = full.split("::")[-1]
        idl_const_names[cname] = full
        defs = by_name.get(cname, [])
        if not defs:
            diffs.append("%s:%d: constant %s is in no .msg" % (idl_path, line, full))
        for rn, path, mt, mv in defs:
            if ct not in PRIMITIVES.get(mt, ()) or float(cv) != float(mv):
                diffs.append("%s: constant %s is '%s %s=%s', the IDL has '%s %s = %s' (%s:%d)" % (
                    path, cname, mt, cname, mv, ct, cname, cv, idl_path, line))
    for cname, defs in sorted(by_name.items()):
        if cname not in idl_const_names:
            for rn, path, mt, mv in defs:
                diffs.append("%s: constant %s=%s is not in the IDL" % (path, cname, mv))
    return diffs, len(structs), len(own)


# ----- .msg -> IDL ---------------------------------------------------------------------------------
def emit_idl(packages, types):
    msgs = {}
    for d in packages:
        msgs.update(load_package(d)[1])
    order, seen = [], set()

    def visit(t, chain):
        if t in seen:
            return
        if t in chain:
            raise Error("recursive message %s" % " -> ".join(chain + [t]))
        if t not in msgs:
            raise Error("no .msg for %s in %s" % (t, ", ".join(packages)))
        for _, ft in msgs[t][0]:
            if ft.base not in PRIMITIVES:
                visit(ft.base, chain + [t])
        seen.add(t)
        order.append(t)

    for t in types:
        parts = t.split("/")
        visit("%s/%s" % (parts[0], parts[-1]), [])
    out = ["// Generated by tests/dds/ros2/msg_idl.py from the .msg files: the types rmw_cyclonedds",
           "// puts on the wire for them (plain CDR, @final). Not tasc's IDL.", ""]
    for t in order:
        pkg, name = t.split("/")
        fields, consts, path = msgs[t]
        out.append("// %s (%s)" % (t, os.path.basename(path)))
        out.append("module %s { module msg { module dds_ {" % pkg)
        out.append("@final struct %s_ {" % name)
        for fname, ft in fields:
            base = PRIMITIVES[ft.base][0] if ft.base in PRIMITIVES else "::" + dds_name(ft.base)
            if ft.string_bound is not None:
                base += "<%d>" % ft.string_bound
            if ft.array == "seq":
                decl = "sequence<%s%s> %s" % (base, ", %d" % ft.array_bound if ft.array_bound is not None else "",
                                               fname)
            elif ft.array == "array":
                decl = "%s %s[%d]" % (base, fname, ft.array_bound)
            else:
                decl = "%s %s" % (base, fname)
            out.append("  %s;" % decl)
        out.append("};")
        out.append("}; }; };")
        out.append("")
    return "\n".join(out)


def main(argv):
    if len(argv) < 2 or argv[1] not in ("check", "idl"):
        print(__doc__)
        return 2
    packages, deps, rest, out = [], [], [], None
    args = argv[2:]
    i = 0
    while i < len(args):
        if args[i] in ("--package", "--dep", "-o"):
            if i + 1 >= len(args):
                print("%s needs a value" % args[i])
                return 2
            if args[i] == "--package":
                packages.append(args[i + 1])
            elif args[i] == "--dep":
                deps.append(args[i + 1])
            else:
                out = args[i + 1]
            i += 2
        else:
            rest.append(args[i])
            i += 1
    try:
        if argv[1] == "check":
            if len(rest) != 1 or not (packages or deps):
                print("usage: msg_idl.py check IDL --package DIR [--dep DIR ...]")
                return 2
            diffs, nstructs, nown = check(rest[0], packages, deps)
            for d in diffs:
                print("DRIFT: " + d)
            if diffs:
                print("FAIL: %d difference(s) between %s and the .msg files" % (len(diffs), rest[0]))
                return 1
            print("OK %s: %d structs, every one the .msg of its name field by field%s" % (
                rest[0], nstructs,
                "; the %d messages of %s all in it" % (nown, ", ".join(packages)) if packages else ""))
            return 0
        if not rest or not out:
            print("usage: msg_idl.py idl --package DIR ... TYPE ... -o OUT")
            return 2
        text = emit_idl(packages, rest)
        os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
        tmp = out + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, out)
        return 0
    except (Error, OSError) as e:
        print("FAIL: %s" % e)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
