#!/usr/bin/env python3
"""Reads mimic's IDL files and writes the companions that fastddsgen does not give us.

Outputs (into OUTDIR):
  mimic/msg/reflect.hpp     per struct: a field visitor `reflect(T&, V&&)`, and type lists
  mimic/msg/all.hpp         includes every generated message header
  type_support.cpp          the facade's TypeSupport for every top-level message (uses
                            fastddsgen's PubSubTypes; compiled into mimic_msgs only)
  mimic/msg/ros2_definitions.hpp
                            per ROS 2 type: its ROS name and its message definition in ROS 2's
                            .msg syntax with its dependencies (MCAP schema encoding "ros2msg")
  cyclone_c_types.c         (with --c-table) a table of idlc C descriptors, for the
                            wire-compatibility test program

It understands the subset of IDL that mimic uses (modules, @final structs, consts, primitive
members, strings, sequences and arrays); anything else is an error, so the IDL stays in that subset.

Top-level messages (topic types) are mimic's structs that begin with a Header, and every ROS 2 type
(a struct in a module <pkg>::msg::dds_, ROS 2's DDS naming; idl/ros2/).
"""
import argparse
import os
import re
import sys

PRIMITIVES = {
    "boolean", "octet", "char", "short", "unsigned short", "long", "unsigned long",
    "long long", "unsigned long long", "float", "double", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string",
}


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"^\s*#[^\n]*", "", text, flags=re.M)
    return text


class Struct:
    def __init__(self, module, name, members, final, source):
        self.module = module
        self.name = name
        self.members = members  # list of (type, name)
        self.final = final
        self.source = source

    @property
    def cpp(self):
        return "::".join(self.module + [self.name])

    @property
    def c(self):
        return "_".join(self.module + [self.name])

    @property
    def ros2(self):
        return len(self.module) == 3 and self.module[1] == "msg" and self.module[2] == "dds_"

    @property
    def ros2_name(self):  # "sensor_msgs/msg/JointState"
        return f"{self.module[0]}/msg/{self.name[:-1]}"

    @property
    def ros2_short(self):  # "sensor_msgs/JointState", as a .msg file names a dependency
        return f"{self.module[0]}/{self.name[:-1]}"

    @property
    def c_topic(self):  # the interop test's topic base for this type
        if self.ros2:
            return f"rt/mimic_interop/{self.module[0]}/{self.name[:-1]}"
        return "interop/" + self.name


ROS2_PRIMITIVES = {
    "boolean": "bool", "octet": "byte", "char": "char", "int8": "int8", "uint8": "uint8",
    "int16": "int16", "uint16": "uint16", "int32": "int32", "uint32": "uint32", "int64": "int64",
    "uint64": "uint64", "float": "float32", "double": "float64", "string": "string",
}


def ros2_field_type(t, structs_by_cpp, source):
    m = re.fullmatch(r"string < (\d+) >", t)
    if m:
        return f"string<={m.group(1)}"
    m = re.fullmatch(r"sequence < (.+) >", t)
    if m:
        return ros2_field_type(m.group(1), structs_by_cpp, source) + "[]"
    if t in ROS2_PRIMITIVES:
        return ROS2_PRIMITIVES[t]
    s = structs_by_cpp.get(t)
    if s is None or not s.ros2:
        sys.exit(f"{source}: ROS 2 member type '{t}' is not a primitive, string, sequence or ROS 2 struct")
    return s.ros2_short


def ros2_definition(top, structs_by_cpp):
    """The message definition ROS 2 tools (rosbag2's MCAP writer, Foxglove) use: the type's own
    fields, then every struct it depends on once, each after a line of 80 '=' and 'MSG: pkg/Type'."""
    def fields(s):
        lines = []
        for (t, name, dims) in s.members:
            ft = ros2_field_type(t, structs_by_cpp, s.source)
            for d in dims:
                ft += f"[{d}]"
            if ft == "uint8[24]" and s.cpp == "rmw_dds_common::msg::dds_::Gid_":
                ft = "char[24]"  # as rmw_dds_common's Gid.msg says it (char is uint8 in ROS 2)
            lines.append(f"{ft} {name}")
        return "\n".join(lines) + "\n"

    def deps(s, out):
        for (t, _, _) in s.members:
            inner = re.sub(r"^sequence < (.+) >$", r"\1", t)
            d = structs_by_cpp.get(inner)
            if d is not None and d.cpp not in [x.cpp for x in out]:
                out.append(d)
                deps(d, out)
        return out

    text = fields(top)
    for d in deps(top, []):
        text += "=" * 80 + "\n" + f"MSG: {d.ros2_short}\n" + fields(d)
    return text


def parse(path):
    text = strip_comments(open(path, encoding="utf-8").read())
    tokens = re.findall(r"@\w+|<|>|\{|\}|;|,|\[|\]|=|[A-Za-z_][A-Za-z_0-9:]*|-?\d+", text)
    structs = []
    stack = []
    i = 0
    annotations = []

    def fail(msg):
        sys.exit(f"{path}: {msg} (near token {i}: {' '.join(tokens[i:i + 8])})")

    while i < len(tokens):
        t = tokens[i]
        if t.startswith("@"):
            annotations.append(t)
            i += 1
        elif t == "module":
            stack.append(tokens[i + 1])
            if tokens[i + 2] != "{":
                fail("expected {")
            i += 3
        elif t == "}":
            if not stack:
                fail("unbalanced }")
            stack.pop()
            i += 1
            if i < len(tokens) and tokens[i] == ";":
                i += 1
        elif t == "const":
            while tokens[i] != ";":
                i += 1
            i += 1
        elif t == "struct":
            name = tokens[i + 1]
            if tokens[i + 2] != "{":
                fail("expected { after struct name")
            i += 3
            members = []
            while tokens[i] != "}":
                decl = []
                while tokens[i] != ";":
                    decl.append(tokens[i])
                    i += 1
                i += 1
                dims = []
                while len(decl) >= 3 and decl[-1] == "]":
                    dims.insert(0, int(decl[-2]))
                    decl = decl[:-3]
                if len(decl) < 2 or "," in decl[-2:]:
                    fail("only one member per declaration is supported")
                members.append((" ".join(decl[:-1]), decl[-1], dims))
            i += 1
            if tokens[i] != ";":
                fail("expected ; after struct")
            i += 1
            structs.append(Struct(list(stack), name, members, "@final" in annotations,
                                  os.path.basename(path)))
            annotations = []
        else:
            fail(f"unsupported IDL construct '{t}'")
    return structs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--c-table", action="store_true")
    ap.add_argument("idl", nargs="+")
    args = ap.parse_args()

    structs = []
    for p in args.idl:
        structs.extend(parse(p))
    seen = {}
    for s in structs:
        if s.cpp in seen:
            continue
        seen[s.cpp] = s
    structs = list(seen.values())
    for s in structs:
        if not s.final:
            sys.exit(f"{s.source}: struct {s.name} must be @final (cross-vendor interop needs XCDR1)")
    ros2 = [s for s in structs if s.ros2]
    for s in ros2:
        if not s.name.endswith("_"):
            sys.exit(f"{s.source}: ROS 2 struct {s.name} must end in '_' (ROS 2's DDS type names)")
    mimic_top = [s for s in structs if not s.ros2 and s.members and s.members[0][1] == "header"]
    top = mimic_top + ros2
    by_cpp = {s.cpp: s for s in structs}

    os.makedirs(os.path.join(args.out, "mimic", "msg"), exist_ok=True)
    headers = sorted({os.path.splitext(os.path.basename(p))[0] for p in args.idl})

    def write(rel, text):
        path = os.path.join(args.out, rel)
        old = open(path, encoding="utf-8").read() if os.path.exists(path) else None
        if old != text:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)

    out = ["// Generated by cmake/mimic_idlgen.py from idl/*.idl. Do not edit.", "#pragma once", ""]
    for h in headers:
        out.append(f'#include "{h}.h"')
    write("mimic/msg/all.hpp", "\n".join(out) + "\n")

    out = ["// Generated by cmake/mimic_idlgen.py from idl/*.idl. Do not edit.",
           "// reflect(msg, visitor) calls visitor(\"field\", msg.field()) for every field in IDL order.",
           "#pragma once", "", '#include "mimic/msg/all.hpp"', "", "namespace mimic::msg {", "",
           "template <class... Ts>", "struct TypeList {};", ""]
    for s in structs:
        out.append(f"template <class V>")
        out.append(f"void reflect(::{s.cpp}& m, V&& v) {{")
        for (_, mname, _) in s.members:
            out.append(f'  v("{mname}", m.{mname}());')
        if not s.members:
            out.append("  (void)m; (void)v;")
        out.append("}")
        out.append("")
    out.append("// Every struct of the IDL; mimic's top-level messages (those that begin with a Header);")
    out.append("// the ROS 2 types (idl/ros2/, every one a possible topic type).")
    out.append("using AllStructs = TypeList<" + ", ".join("::" + s.cpp for s in structs) + ">;")
    out.append("using AllMessages = TypeList<" + ", ".join("::" + s.cpp for s in mimic_top) + ">;")
    out.append("using Ros2Messages = TypeList<" + ", ".join("::" + s.cpp for s in ros2) + ">;")
    out.append("// Every topic type: both lists (mimic echo / record / play, the CDR robustness tests).")
    out.append("using EveryMessage = TypeList<" + ", ".join("::" + s.cpp for s in top) + ">;")
    out.append("")
    out.append("template <class T> struct TypeName;")
    for s in structs:
        out.append(f'template <> struct TypeName<::{s.cpp}> {{ static constexpr const char* value = "{s.cpp}"; }};')
    out.append("")
    out.append("}  // namespace mimic::msg")
    write("mimic/msg/reflect.hpp", "\n".join(out) + "\n")

    out = ["// Generated by cmake/mimic_idlgen.py from idl/*.idl. Do not edit.",
           '#include "mimic/core/type_support_impl.hpp"']
    for h in headers:
        out.append(f'#include "{h}PubSubTypes.h"')
    out.append("")
    out.append("namespace mimic::dds {")
    for s in top:
        out.append(f"template <> const TypeSupport& type_support<::{s.cpp}>() {{")
        out.append(f"  static const TypeSupport ts = make_type_support<::{s.cpp}, ::{s.cpp}PubSubType>();")
        out.append("  return ts;")
        out.append("}")
    out.append("}  // namespace mimic::dds")
    write("type_support.cpp", "\n".join(out) + "\n")

    out = ["// Generated by cmake/mimic_idlgen.py from idl/ros2/*.idl. Do not edit.",
           "// Ros2Definition<T>: the ROS 2 name (\"pkg/msg/Type\") and the message definition in .msg",
           "// syntax with every dependency after it (rosbag2 / MCAP schema encoding \"ros2msg\").",
           "#pragma once", "", '#include "mimic/msg/all.hpp"', "", "namespace mimic::msg {", "",
           "template <class T> struct Ros2Definition;"]
    for s in ros2:
        text = ros2_definition(s, by_cpp)
        out.append(f"template <> struct Ros2Definition<::{s.cpp}> {{")
        out.append(f'  static constexpr const char* name = "{s.ros2_name}";')
        literal = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        out.append(f'  static constexpr const char* text = "{literal}";')
        out.append("};")
    out.append("")
    out.append("}  // namespace mimic::msg")
    write("mimic/msg/ros2_definitions.hpp", "\n".join(out) + "\n")

    if args.c_table:
        out = ["/* Generated by cmake/mimic_idlgen.py from idl/*.idl. Do not edit. */",
               "#include <stddef.h>", '#include "dds/dds.h"']
        for h in headers:
            out.append(f'#include "{h}.h"')
        out.append("struct mimic_c_type { const char* name; const dds_topic_descriptor_t* desc; const char* topic; };")
        out.append("const struct mimic_c_type mimic_c_types[] = {")
        for s in top:
            out.append(f'  {{"{s.cpp}", &{s.c}_desc, "{s.c_topic}"}},')
        out.append("  {NULL, NULL, NULL}};")
        write("cyclone_c_types.c", "\n".join(out) + "\n")


if __name__ == "__main__":
    main()
