#!/usr/bin/env python3
"""Turns the IDL that `rosidl translate --to idl` writes into IDL that DDS IDL compilers
(fastddsgen 2.3, Cyclone DDS's idlc) accept and whose types carry the names ROS 2 uses on the
wire.

rosidl's output names a type `pkg::msg::T`; ROS 2's middleware layers (rmw_fastrtps,
rmw_cyclonedds) register it as `pkg::msg::dds_::T_`, so a DDS tool must use that name to match
a ROS 2 node. The output also has no include guards (fastddsgen and idlc then see a struct
twice when two files include the same one) and carries comments as @verbatim annotations whose
text fastddsgen cannot parse. For each IN_DIR/PKG/msg/T.idl this writes OUT_DIR/PKG/msg/T.idl
with:
  - an include guard;
  - every struct inside a module dds_ and named T_, every reference to one renamed alike;
  - @verbatim comments as // comments, @default annotations as // comments (a default does not
    change the bytes on the wire).
Anything else rosidl can write (constants, fixed-size arrays as typedefs, services) is refused
with the file and line: the messages of ros2/msg need none of it.

usage: idl_fixup.py IN_DIR OUT_DIR [--names FILE]
  --names FILE: also writes the full wire name of every struct, sorted, one per line.
Exit 0, or 1 with a message naming the file and line.
"""

import argparse
import os
import re
import sys

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
RE_INCLUDE = re.compile(r'^#include "(' + IDENT + r')/msg/(' + IDENT + r')\.idl"$')
RE_MODULE = re.compile(r"^module (" + IDENT + r") \{$")
RE_STRUCT = re.compile(r"^struct (" + IDENT + r") \{$")
RE_MEMBER = re.compile(r"^(.+) (" + IDENT + r");$")
RE_REF = re.compile(r"\b(" + IDENT + r")::msg::(" + IDENT + r")\b")
RE_DEFAULT = re.compile(r"^@default \(value=(.*)\)$")
RE_STRING = re.compile(r'"((?:[^"\\]|\\.)*)"')
# Member types: the IDL 4 basic types rosidl writes for .msg primitives (both compilers accept
# them), strings, and references to structs, each possibly in a sequence.
BASIC = {"boolean", "octet", "char", "wchar", "float", "double", "long double", "int8",
         "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "string",
         "wstring"}


class FixupError(Exception):
    pass


def unescape(literal):
    out, i = [], 0
    while i < len(literal):
        c = literal[i]
        if c == "\\" and i + 1 < len(literal):
            nxt = literal[i + 1]
            out.append({"n": "\n", "t": "\t", '"': '"', "\\": "\\"}.get(nxt, nxt))
            i += 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


def wire_type(t, where):
    """The member type t with every struct reference renamed, after checking it."""
    inner = t
    m = re.fullmatch(r"sequence<(.+?)(?:, *[0-9]+)?>", t)
    if m:
        inner = m.group(1)
    m = re.fullmatch(r"string<[0-9]+>", inner)
    if inner in BASIC or m:
        return t
    if not RE_REF.fullmatch(inner):
        raise FixupError(f"{where}: member type '{t}' is not one this post-processor knows")
    return RE_REF.sub(lambda r: f"{r.group(1)}::msg::dds_::{r.group(2)}_", t)


def fix_file(path, package, name, known):
    """The fixed text of rosidl's PACKAGE/msg/NAME.idl and the wire names of its structs."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    guard = f"FLOCKMAP_ROS2__{package.upper()}__MSG__{name.upper()}__IDL"
    out = [f"#ifndef {guard}", f"#define {guard}"]
    structs = []
    depth = 0  # 0: file, 1: module PACKAGE, 2: module msg, 3: struct
    i = 0
    while i < len(lines):
        raw = lines[i]
        where = f"{path}:{i + 1}"
        line = raw.strip()
        indent = raw[: len(raw) - len(raw.lstrip())]
        if depth >= 2:
            indent += "  "  # inside the added module dds_
        i += 1
        if line == "" or line.startswith("//"):
            out.append(raw)
            continue
        if line.startswith("#include"):
            m = RE_INCLUDE.match(line)
            if not m or depth != 0:
                raise FixupError(f"{where}: include '{line}' is not of a message of a package")
            if (m.group(1), m.group(2)) not in known:
                raise FixupError(f"{where}: includes {m.group(1)}/msg/{m.group(2)}.idl, which is "
                                 "not among the input files")
            out.append(raw)
            continue
        if line.startswith("@verbatim"):
            # @verbatim (language="comment", text=
            #   "line one" "\n"
            #   "line two")
            text = line
            while not text.rstrip().endswith(")"):
                if i >= len(lines):
                    raise FixupError(f"{where}: @verbatim annotation not closed")
                text += " " + lines[i].strip()
                i += 1
            if 'language="comment"' not in text:
                raise FixupError(f"{where}: @verbatim of another language than comment")
            body = text.split("text=", 1)[-1]
            comment = "".join(unescape(s) for s in RE_STRING.findall(body))
            for c in comment.split("\n"):
                out.append(f"{indent}// {c}".rstrip())
            continue
        m = RE_DEFAULT.match(line)
        if m:
            out.append(f"{indent}// default: {m.group(1)}")
            continue
        if line.startswith("@"):
            raise FixupError(f"{where}: annotation '{line}' is not one this post-processor knows")
        m = RE_MODULE.match(line)
        if m and depth == 0:
            if m.group(1) != package:
                raise FixupError(f"{where}: module {m.group(1)} in a file of package {package}")
            out.append(raw)
            depth = 1
            continue
        if m and depth == 1:
            if m.group(1) != "msg":
                raise FixupError(f"{where}: module {package}::{m.group(1)}: only messages (module "
                                 "msg) are supported, no services, actions or constants")
            out.append(raw)
            out.append(f"{indent}  module dds_ {{")
            depth = 2
            continue
        m = RE_STRUCT.match(line)
        if m and depth == 2:
            if m.group(1) != name:
                raise FixupError(f"{where}: struct {m.group(1)} in {name}.idl")
            out.append(f"{indent}struct {name}_ {{")
            structs.append(f"{package}::msg::dds_::{name}_")
            depth = 3
            continue
        if line == "};" and depth > 0:
            if depth == 3:
                out.append(f"{indent}}};")
            elif depth == 2:
                out.append(f"{indent}}};")  # module dds_
                out.append(raw)
            else:
                out.append(raw)
            depth -= 1
            continue
        m = RE_MEMBER.match(line)
        if m and depth == 3:
            out.append(f"{indent}{wire_type(m.group(1), where)} {m.group(2)};")
            continue
        raise FixupError(f"{where}: '{line}' is not something this post-processor knows "
                         "(constants, typedefs and fixed-size arrays are not supported)")
    if depth != 0:
        raise FixupError(f"{path}: ends inside a module or struct")
    if not structs:
        raise FixupError(f"{path}: no struct {name}")
    while out and out[-1] == "":
        out.pop()
    out.append(f"#endif  // {guard}")
    return "\n".join(out) + "\n", structs


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("in_dir")
    ap.add_argument("out_dir")
    ap.add_argument("--names")
    a = ap.parse_args(argv)
    files = []
    if not os.path.isdir(a.in_dir):
        print(f"idl_fixup.py: {a.in_dir}: not a directory", file=sys.stderr)
        return 1
    for package in sorted(os.listdir(a.in_dir)):
        msg_dir = os.path.join(a.in_dir, package, "msg")
        if not os.path.isdir(msg_dir):
            continue
        for f in sorted(os.listdir(msg_dir)):
            if f.endswith(".idl"):
                files.append((package, f[: -len(".idl")]))
    if not files:
        print(f"idl_fixup.py: {a.in_dir}: no PACKAGE/msg/*.idl files", file=sys.stderr)
        return 1
    known = set(files)
    names = []
    try:
        for package, name in files:
            text, structs = fix_file(os.path.join(a.in_dir, package, "msg", name + ".idl"),
                                     package, name, known)
            names += structs
            out_dir = os.path.join(a.out_dir, package, "msg")
            os.makedirs(out_dir, exist_ok=True)
            with open(os.path.join(out_dir, name + ".idl"), "w", encoding="utf-8") as f:
                f.write(text)
    except FixupError as e:
        print(f"idl_fixup.py: {e}", file=sys.stderr)
        return 1
    if a.names:
        with open(a.names, "w", encoding="utf-8") as f:
            f.write("".join(n + "\n" for n in sorted(names)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
