#!/usr/bin/env python3
"""Generates the vendor-neutral wire types and both vendors' converters from the IDL.

The IDL in idl/ is the single source of the wire contract. fastddsgen and idlc generate
each vendor's own types; this script generates, from the same file:

  wire/coopnav/wire/messages.hpp        plain C++ structs (coopnav::wire), used by all code
  wire/coopnav/wire/testing.hpp         fully populated deterministic samples, for tests
  fastdds/coopnav_wire_fastdds.hpp      neutral <-> Fast DDS generated classes
  cyclonedds/coopnav_wire_cyclonedds.hpp neutral <-> Cyclone DDS generated C structs

so that no code outside the two middleware backends sees a vendor type, and a field added to
the IDL reaches every layer without hand-written glue (rmw's approach, where ROS message
structs are the neutral types and each backend owns the CDR mapping).

It accepts the common IDL subset of DDS-NOTES (modules, enums, @final structs with @key,
primitive members, sequences, fixed arrays) and rejects anything else with file:line.

Usage: gen_wire.py IDL OUTDIR
"""
import re
import sys
from pathlib import Path

PRIMITIVES = {
    "boolean": "bool", "octet": "std::uint8_t", "char": "char",
    "int8": "std::int8_t", "uint8": "std::uint8_t",
    "int16": "std::int16_t", "short": "std::int16_t", "uint16": "std::uint16_t",
    "int32": "std::int32_t", "long": "std::int32_t", "uint32": "std::uint32_t",
    "int64": "std::int64_t", "uint64": "std::uint64_t",
    "float": "float", "double": "double",
}
FLOATING = {"float", "double"}

TOKEN = re.compile(r"@\w+|[A-Za-z_]\w*|::|\d+|[{}();<>,\[\]]")


class IdlError(Exception):
    pass


class Member:
    def __init__(self, name, type_, seq=False, bound=None, array=None, key=False):
        self.name, self.type, self.seq, self.bound, self.array, self.key = (
            name, type_, seq, bound, array, key)


class Struct:
    def __init__(self, name, scope):
        self.name, self.scope, self.members = name, scope, []

    @property
    def keyed(self):
        return any(m.key for m in self.members)


class Enum:
    def __init__(self, name, scope, values):
        self.name, self.scope, self.values = name, scope, values


def tokenize(text, path):
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    tokens = []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.split("//", 1)[0]
        pos = 0
        for m in TOKEN.finditer(line):
            gap = line[pos:m.start()].strip()
            if gap:
                raise IdlError(f"{path}:{lineno}: unexpected '{gap}'")
            tokens.append((m.group(0), lineno))
            pos = m.end()
        if line[pos:].strip():
            raise IdlError(f"{path}:{lineno}: unexpected '{line[pos:].strip()}'")
    return tokens


class Parser:
    def __init__(self, tokens, path):
        self.t, self.i, self.path = tokens, 0, path
        self.structs, self.enums, self.types = [], [], {}

    def peek(self):
        return self.t[self.i][0] if self.i < len(self.t) else None

    def next(self):
        if self.i >= len(self.t):
            raise IdlError(f"{self.path}: unexpected end of file")
        tok = self.t[self.i]
        self.i += 1
        return tok[0]

    def expect(self, value):
        line = self.t[self.i][1] if self.i < len(self.t) else "EOF"
        got = self.next()
        if got != value:
            raise IdlError(f"{self.path}:{line}: expected '{value}', got '{got}'")

    def fail(self, msg):
        line = self.t[min(self.i, len(self.t) - 1)][1]
        raise IdlError(f"{self.path}:{line}: {msg}")

    def parse(self, scope=()):
        while self.peek() is not None and self.peek() != "}":
            annotations = []
            while self.peek() and self.peek().startswith("@"):
                annotations.append(self.next())
            kw = self.next()
            if kw == "module":
                name = self.next()
                self.expect("{")
                self.parse(scope + (name,))
                self.expect("}")
                self.expect(";")
            elif kw == "enum":
                self.parse_enum(scope)
            elif kw == "struct":
                if "@final" not in annotations:
                    self.fail("every struct must be @final (common IDL subset, see DDS-NOTES)")
                self.parse_struct(scope)
            else:
                self.fail(f"unsupported declaration '{kw}'")

    def parse_enum(self, scope):
        name = self.next()
        self.expect("{")
        values = []
        while self.peek() != "}":
            values.append(self.next())
            if self.peek() == ",":
                self.next()
        self.expect("}")
        self.expect(";")
        e = Enum(name, scope, values)
        self.enums.append(e)
        self.types[name] = e

    def parse_type(self):
        tok = self.next()
        if tok == "sequence":
            self.expect("<")
            elem = self.parse_type()
            bound = None
            if self.peek() == ",":
                self.next()
                bound = int(self.next())
            self.expect(">")
            if isinstance(elem, tuple):
                self.fail("nested sequences are not in the supported subset")
            return ("seq", elem, bound)
        if tok == "unsigned":
            tok = "u" + {"short": "int16", "long": "int32"}[self.next()]
        if tok == "long" and self.peek() == "long":
            self.next()
            tok = "int64"
        if tok in PRIMITIVES or tok in self.types:
            return tok
        self.fail(f"unknown or unsupported type '{tok}'")

    def parse_struct(self, scope):
        s = Struct(self.next(), scope)
        self.expect("{")
        while self.peek() != "}":
            key = False
            while self.peek().startswith("@"):
                ann = self.next()
                if ann != "@key":
                    self.fail(f"unsupported member annotation {ann}")
                key = True
            t = self.parse_type()
            name = self.next()
            array = None
            if self.peek() == "[":
                self.next()
                array = int(self.next())
                self.expect("]")
            self.expect(";")
            if isinstance(t, tuple):
                s.members.append(Member(name, t[1], seq=True, bound=t[2], key=key))
            else:
                s.members.append(Member(name, t, array=array, key=key))
        self.expect("}")
        self.expect(";")
        self.structs.append(s)
        self.types[s.name] = s


def neutral_type(p, t):
    return PRIMITIVES.get(t, t)


def emit_messages(p, idl_name):
    out = [f"// Generated by idl/gen_wire.py from {idl_name}. Do not edit.",
           "#ifndef COOPNAV__WIRE__MESSAGES_HPP_", "#define COOPNAV__WIRE__MESSAGES_HPP_", "",
           "#include <array>", "#include <cmath>", "#include <cstddef>", "#include <cstdint>",
           "#include <vector>", "", "namespace coopnav::wire", "{", "",
           "/// Id value meaning \"none\" wherever an id is optional.",
           "constexpr std::uint32_t kNone = 0xFFFFFFFFu;", ""]
    for e in p.enums:
        out.append(f"enum class {e.name} : std::uint32_t")
        out.append("{")
        out += [f"  {v} = {i}," for i, v in enumerate(e.values)]
        out.append("};")
        out.append(f"constexpr std::uint32_t k{e.name}Count = {len(e.values)};")
        out.append("")
    for s in p.structs:
        out.append(f"/// Wire type {'::'.join(s.scope + (s.name,))}.")
        out.append(f"struct {s.name}")
        out.append("{")
        for m in s.members:
            t = neutral_type(p, m.type)
            init = "{}"
            if m.seq:
                out.append(f"  std::vector<{t}> {m.name};" + (f"  // at most {m.bound}" if m.bound else ""))
            elif m.array:
                out.append(f"  std::array<{t}, {m.array}> {m.name}{{}};")
            else:
                out.append(f"  {t} {m.name}{init};" + ("  // key" if m.key else ""))
        out.append(f"  bool operator==(const {s.name}& o) const")
        out.append("  {")
        cmp = " && ".join(f"{m.name} == o.{m.name}" for m in s.members) or "true"
        out.append(f"    return {cmp};")
        out.append("  }")
        out.append(f"  bool operator!=(const {s.name}& o) const {{ return !(*this == o); }}")
        out.append("};")
        out.append("")
    # Structural validity: sizes within IDL bounds, enums in range, floating values finite.
    # Backends refuse to send an invalid sample and receivers drop one (W7 hostile input).
    for s in p.structs:
        out.append(f"inline bool is_valid(const {s.name}& m);")
    out.append("")
    for s in p.structs:
        out.append(f"/// True when every field of {s.name} is representable on the wire: sequence")
        out.append("/// lengths within their IDL bounds, enum values declared, floating values finite.")
        out.append(f"inline bool is_valid(const {s.name}& m)")
        out.append("{")
        for m in s.members:
            ref = f"m.{m.name}"
            if m.seq:
                if m.bound:
                    out.append(f"  if ({ref}.size() > {m.bound}) return false;")
                item = check_expr(p, m.type, "x")
                if item:
                    out.append(f"  for (const auto& x : {ref}) if (!({item})) return false;")
            elif m.array:
                item = check_expr(p, m.type, "x")
                if item:
                    out.append(f"  for (const auto& x : {ref}) if (!({item})) return false;")
            else:
                item = check_expr(p, m.type, ref)
                if item:
                    out.append(f"  if (!({item})) return false;")
        out.append("  (void)m;")
        out.append("  return true;")
        out.append("}")
        out.append("")
    topics = [s for s in p.structs if s.keyed]
    out.append("/// The top-level (keyed) message types: one DDS topic type each.")
    out.append("enum class MsgType : std::uint8_t")
    out.append("{")
    out += [f"  {s.name} = {i}," for i, s in enumerate(topics)]
    out.append("};")
    out.append(f"constexpr std::size_t kMsgTypeCount = {len(topics)};")
    out.append("")
    out.append("/// X-macro over the topic types, for backends that dispatch on MsgType.")
    out.append("#define COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(X) " + " ".join(f"X({s.name})" for s in topics))
    out.append("")
    out.append("template <class T> struct MsgTraits;")
    for s in topics:
        key = next(m for m in s.members if m.key)
        full = "::".join(s.scope + (s.name,))
        out.append(f"template <> struct MsgTraits<{s.name}>")
        out.append("{")
        out.append(f"  static constexpr MsgType type = MsgType::{s.name};")
        out.append(f"  static constexpr const char* type_name = \"{full}\";")
        out.append(f"  static std::uint32_t key(const {s.name}& m) {{ return m.{key.name}; }}")
        out.append("};")
    out.append("")
    out.append("/// Fully scoped IDL type name, identical on both vendors (cross-vendor matching needs it).")
    out.append("inline const char* type_name(MsgType t)")
    out.append("{")
    out.append("  switch (t) {")
    for s in topics:
        out.append(f"    case MsgType::{s.name}: return MsgTraits<{s.name}>::type_name;")
    out.append("  }")
    out.append("  return \"?\";")
    out.append("}")
    out.append("")
    out.append("}  // namespace coopnav::wire")
    out.append("")
    out.append("#endif  // COOPNAV__WIRE__MESSAGES_HPP_")
    return "\n".join(out) + "\n"


def check_expr(p, t, ref):
    if t in FLOATING:
        return f"std::isfinite({ref})"
    d = p.types.get(t)
    if isinstance(d, Enum):
        return f"static_cast<std::uint32_t>({ref}) < k{d.name}Count"
    if isinstance(d, Struct):
        return f"is_valid({ref})"
    return None


def emit_testing(p, idl_name):
    """Deterministic samples with every field set, for round-trip tests of the wire."""
    out = [f"// Generated by idl/gen_wire.py from {idl_name}. Do not edit. For tests only.",
           "#ifndef COOPNAV__WIRE__TESTING_HPP_", "#define COOPNAV__WIRE__TESTING_HPP_", "",
           "#include \"coopnav/wire/messages.hpp\"", "", "namespace coopnav::wire::testing", "{", "",
           "/// Fills every field of `m` from `seed` (keys = seed, sequences of 3 elements), so that a",
           "/// receiver can rebuild the expected sample from the key alone.", ""]
    for s in p.structs:
        out.append(f"inline void fill(std::uint32_t seed, {s.name}& m);")
    out.append("")
    for s in p.structs:
        out.append(f"inline void fill(std::uint32_t seed, {s.name}& m)")
        out.append("{")
        for i, m in enumerate(s.members):
            k = i + 1
            d = p.types.get(m.type)

            def value(expr_idx, t=m.type, d=d):
                if isinstance(d, Enum):
                    return f"static_cast<{d.name}>((seed + {expr_idx}) % k{d.name}Count)"
                if t == "boolean":
                    return f"((seed + {expr_idx}) % 2 == 1)"
                if t in FLOATING:
                    return f"static_cast<{PRIMITIVES[t]}>(seed * 0.5 + {expr_idx} + 0.25)"
                return f"static_cast<{PRIMITIVES[t]}>(seed * 7u + {expr_idx})"
            if m.key:
                out.append(f"  m.{m.name} = seed;")
            elif isinstance(d, Struct):
                if m.seq:
                    out.append(f"  m.{m.name}.resize(3);")
                    out.append(f"  for (std::uint32_t i = 0; i < 3; ++i) fill(seed + {k} + i, m.{m.name}[i]);")
                elif m.array:
                    out.append(f"  for (std::uint32_t i = 0; i < {m.array}; ++i) fill(seed + {k} + i, m.{m.name}[i]);")
                else:
                    out.append(f"  fill(seed + {k}, m.{m.name});")
            elif m.seq:
                out.append(f"  m.{m.name}.clear();")
                out.append(f"  for (std::uint32_t i = 0; i < 3; ++i) m.{m.name}.push_back({value(f'{k} + i')});")
            elif m.array:
                out.append(f"  for (std::uint32_t i = 0; i < {m.array}; ++i) m.{m.name}[i] = {value(f'{k} + i')};")
            else:
                out.append(f"  m.{m.name} = {value(k)};")
        out.append("}")
        out.append("")
    out += ["}  // namespace coopnav::wire::testing", "", "#endif  // COOPNAV__WIRE__TESTING_HPP_"]
    return "\n".join(out) + "\n"


def emit_fastdds(p, idl_stem):
    out = ["// Generated by idl/gen_wire.py. Do not edit. Included only by the Fast DDS backend.",
           "#ifndef COOPNAV__WIRE__FASTDDS_HPP_", "#define COOPNAV__WIRE__FASTDDS_HPP_", "",
           f"#include \"{idl_stem}.h\"", f"#include \"{idl_stem}PubSubTypes.h\"", "",
           "#include \"coopnav/wire/messages.hpp\"", "", "namespace coopnav::wire::fastdds", "{", ""]

    def vt(s):
        return "::" + "::".join(s.scope + (s.name,))

    for s in p.structs:
        out.append(f"inline void to_vendor(const wire::{s.name}& in, {vt(s)}& out);")
        out.append(f"inline void from_vendor(const {vt(s)}& in, wire::{s.name}& out);")
    out.append("")
    for s in p.structs:
        to, frm = [], []
        for m in s.members:
            d = p.types.get(m.type)
            if isinstance(d, Enum):
                vty = vt(d)
                if m.seq or m.array:
                    to.append(f"  out.{m.name}().clear();" if m.seq else "")
                    if m.seq:
                        to.append(f"  for (auto x : in.{m.name}) out.{m.name}().push_back(static_cast<{vty}>(x));")
                        frm.append(f"  out.{m.name}.clear();")
                        frm.append(f"  for (auto x : in.{m.name}()) out.{m.name}.push_back(static_cast<wire::{d.name}>(x));")
                    else:
                        to.append(f"  for (std::size_t i = 0; i < {m.array}; ++i) out.{m.name}()[i] = static_cast<{vty}>(in.{m.name}[i]);")
                        frm.append(f"  for (std::size_t i = 0; i < {m.array}; ++i) out.{m.name}[i] = static_cast<wire::{d.name}>(in.{m.name}()[i]);")
                else:
                    to.append(f"  out.{m.name}(static_cast<{vty}>(in.{m.name}));")
                    frm.append(f"  out.{m.name} = static_cast<wire::{d.name}>(in.{m.name}());")
            elif isinstance(d, Struct):
                if m.seq:
                    to.append(f"  out.{m.name}().resize(in.{m.name}.size());")
                    to.append(f"  for (std::size_t i = 0; i < in.{m.name}.size(); ++i) to_vendor(in.{m.name}[i], out.{m.name}()[i]);")
                    frm.append(f"  out.{m.name}.resize(in.{m.name}().size());")
                    frm.append(f"  for (std::size_t i = 0; i < in.{m.name}().size(); ++i) from_vendor(in.{m.name}()[i], out.{m.name}[i]);")
                elif m.array:
                    to.append(f"  for (std::size_t i = 0; i < {m.array}; ++i) to_vendor(in.{m.name}[i], out.{m.name}()[i]);")
                    frm.append(f"  for (std::size_t i = 0; i < {m.array}; ++i) from_vendor(in.{m.name}()[i], out.{m.name}[i]);")
                else:
                    to.append(f"  to_vendor(in.{m.name}, out.{m.name}());")
                    frm.append(f"  from_vendor(in.{m.name}(), out.{m.name});")
            else:
                to.append(f"  out.{m.name}(in.{m.name});")
                frm.append(f"  out.{m.name} = in.{m.name}();")
        out.append(f"inline void to_vendor(const wire::{s.name}& in, {vt(s)}& out)")
        out.append("{")
        out += [line for line in to if line]
        out.append("}")
        out.append(f"inline void from_vendor(const {vt(s)}& in, wire::{s.name}& out)")
        out.append("{")
        out += frm
        out.append("}")
        out.append("")
    out.append("/// Vendor type and its TopicDataType, per neutral topic type.")
    out.append("template <class T> struct VendorType;")
    for s in p.structs:
        if s.keyed:
            out.append(f"template <> struct VendorType<wire::{s.name}>")
            out.append(f"{{ using Type = {vt(s)}; using PubSubType = {vt(s)}PubSubType; }};")
    out += ["", "}  // namespace coopnav::wire::fastdds", "", "#endif  // COOPNAV__WIRE__FASTDDS_HPP_"]
    return "\n".join(out) + "\n"


def emit_cyclonedds(p, idl_stem):
    out = ["// Generated by idl/gen_wire.py. Do not edit. Included only by the Cyclone DDS backend.",
           "#ifndef COOPNAV__WIRE__CYCLONEDDS_HPP_", "#define COOPNAV__WIRE__CYCLONEDDS_HPP_", "",
           "#include <cstring>", "", "#include <dds/dds.h>", "", "extern \"C\" {",
           f"#include \"{idl_stem}.h\"", "}", "",
           "#include \"coopnav/wire/messages.hpp\"", "", "namespace coopnav::wire::cyclonedds", "{", ""]

    def ct(t):
        if t in PRIMITIVES:
            return PRIMITIVES[t]
        d = p.types[t]
        return "_".join(d.scope + (d.name,))

    for s in p.structs:
        out.append(f"inline void to_vendor(const wire::{s.name}& in, {ct(s.name)}& out);")
        out.append(f"inline void from_vendor(const {ct(s.name)}& in, wire::{s.name}& out);")
    out.append("")
    for s in p.structs:
        to, frm = [], []
        for m in s.members:
            d = p.types.get(m.type)
            elem_c = ct(m.type)
            if isinstance(d, Struct):
                conv_to = lambda src, dst: f"to_vendor({src}, {dst});"
                conv_from = lambda src, dst: f"from_vendor({src}, {dst});"
            elif isinstance(d, Enum):
                conv_to = lambda src, dst, c=elem_c: f"{dst} = static_cast<{c}>({src});"
                conv_from = lambda src, dst, n=d.name: f"{dst} = static_cast<wire::{n}>({src});"
            else:
                conv_to = lambda src, dst: f"{dst} = {src};"
                conv_from = lambda src, dst: f"{dst} = {src};"
            if m.seq:
                n = f"in.{m.name}.size()"
                to.append(f"  out.{m.name}._length = out.{m.name}._maximum = static_cast<uint32_t>({n});")
                to.append(f"  out.{m.name}._buffer = {n} ? static_cast<{elem_c}*>(dds_alloc({n} * sizeof({elem_c}))) : nullptr;")
                to.append(f"  out.{m.name}._release = true;")
                if isinstance(d, Struct):
                    to.append(f"  if ({n}) std::memset(out.{m.name}._buffer, 0, {n} * sizeof({elem_c}));")
                to.append(f"  for (std::size_t i = 0; i < {n}; ++i) {conv_to(f'in.{m.name}[i]', f'out.{m.name}._buffer[i]')}")
                frm.append(f"  out.{m.name}.resize(in.{m.name}._length);")
                frm.append(f"  for (std::size_t i = 0; i < in.{m.name}._length; ++i) {conv_from(f'in.{m.name}._buffer[i]', f'out.{m.name}[i]')}")
            elif m.array:
                to.append(f"  for (std::size_t i = 0; i < {m.array}; ++i) {conv_to(f'in.{m.name}[i]', f'out.{m.name}[i]')}")
                frm.append(f"  for (std::size_t i = 0; i < {m.array}; ++i) {conv_from(f'in.{m.name}[i]', f'out.{m.name}[i]')}")
            else:
                to.append("  " + conv_to(f"in.{m.name}", f"out.{m.name}"))
                frm.append("  " + conv_from(f"in.{m.name}", f"out.{m.name}"))
        out.append("/// `out` must be zero-initialised; sequence buffers come from dds_alloc and are")
        out.append("/// freed with dds_sample_free(..., DDS_FREE_CONTENTS).")
        out.append(f"inline void to_vendor(const wire::{s.name}& in, {ct(s.name)}& out)")
        out.append("{")
        out += to
        out.append("}")
        out.append(f"inline void from_vendor(const {ct(s.name)}& in, wire::{s.name}& out)")
        out.append("{")
        out += frm
        out.append("}")
        out.append("")
    out.append("/// Vendor C type and topic descriptor, per neutral topic type.")
    out.append("template <class T> struct VendorType;")
    for s in p.structs:
        if s.keyed:
            out.append(f"template <> struct VendorType<wire::{s.name}>")
            out.append(f"{{ using Type = {ct(s.name)}; static const dds_topic_descriptor_t* descriptor() {{ return &{ct(s.name)}_desc; }} }};")
    out += ["", "}  // namespace coopnav::wire::cyclonedds", "", "#endif  // COOPNAV__WIRE__CYCLONEDDS_HPP_"]
    return "\n".join(out) + "\n"


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    idl, outdir = Path(sys.argv[1]), Path(sys.argv[2])
    try:
        p = Parser(tokenize(idl.read_text(), idl), idl)
        p.parse()
        if p.peek() is not None:
            p.fail("unbalanced '}'")
    except (IdlError, OSError) as e:
        print(f"gen_wire: {e}", file=sys.stderr)
        return 1
    files = {
        outdir / "wire" / "coopnav" / "wire" / "messages.hpp": emit_messages(p, idl.name),
        outdir / "wire" / "coopnav" / "wire" / "testing.hpp": emit_testing(p, idl.name),
        outdir / "fastdds" / "coopnav_wire_fastdds.hpp": emit_fastdds(p, idl.stem),
        outdir / "cyclonedds" / "coopnav_wire_cyclonedds.hpp": emit_cyclonedds(p, idl.stem),
    }
    for path, text in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        # Only rewrite on change, so an unchanged IDL does not rebuild every dependent.
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
