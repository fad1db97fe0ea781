#!/usr/bin/env python3
"""Generates the C++ side of the uORB message contract from msg/*.msg (PX4 format).

For each message: a packed C++ struct (fields ordered by alignment so the layout has no holes,
explicit trailing padding), its constants, and one topic metadata object per topic the message
declares (`# TOPICS a b`, default: the snake_case file name). The metadata carries the ULog field
description string, so the logger writes exactly the bytes the struct holds.

With --idl-out / --dds-out / --ros-package it also writes the DDS side of the same messages
(Tools/msg/interfaces.py): IDL in rosidl layout, the bridge's type table with the ROS 2 type
hashes, and the ROS 2 package omnindt_msgs; --px4-msgs adds the px4_msgs wire layouts.

Errors are reported as `file:line: error: what` and the exit code is 1, so CMake fails the build.
Only the Python standard library is used.
"""
import argparse
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import interfaces  # noqa: E402  (the DDS / ROS 2 outputs of the same parse)

PRIMITIVES = {
    # msg type: (C++ type, ULog type, size)
    "bool": ("bool", "bool", 1),
    "char": ("char", "char", 1),
    "int8": ("int8_t", "int8_t", 1),
    "uint8": ("uint8_t", "uint8_t", 1),
    "byte": ("uint8_t", "uint8_t", 1),
    "int16": ("int16_t", "int16_t", 2),
    "uint16": ("uint16_t", "uint16_t", 2),
    "int32": ("int32_t", "int32_t", 4),
    "uint32": ("uint32_t", "uint32_t", 4),
    "int64": ("int64_t", "int64_t", 8),
    "uint64": ("uint64_t", "uint64_t", 8),
    "float32": ("float", "float", 4),
    "float64": ("double", "double", 8),
}
INTEGER_TYPES = {"bool", "char", "int8", "uint8", "byte", "int16", "uint16", "int32", "uint32", "int64", "uint64"}
NAME_RE = re.compile(r"^[a-z][a-z0-9_]*$")
CONST_RE = re.compile(r"^[A-Z][A-Z0-9_]*$")
TYPE_RE = re.compile(r"^([A-Za-z][A-Za-z0-9]*)(?:\[(\d+)\])?$")
MAX_QUEUE = 64
# IDL 4.2 keywords (case-insensitive there): a field or constant with one of these names cannot be
# put on DDS (fastddsgen and rosidl refuse the IDL), so it is refused here with its line.
IDL_KEYWORDS = set("""abstract any alias attribute bitfield bitmask bitset boolean case char component connector
const consumes context custom default double exception emits enum eventtype factory false finder fixed float
getraises getter home import in inout interface local long manages map mirrorport module multiple native object
octet oneway out primarykey private port porttype provides public publishes raises readonly setraises setter
sequence short string struct supports switch true truncatable typedef typeid typename typeprefix unsigned union
uses valuebase valuetype void wchar wstring int8 uint8 int16 uint16 int32 uint32 int64 uint64""".split())


class MsgError(Exception):
    def __init__(self, path, line, what):
        super().__init__(f"{path}:{line}: error: {what}")


def snake_case(camel):
    s = re.sub(r"(.)([A-Z][a-z]+)", r"\1_\2", camel)
    return re.sub(r"([a-z0-9])([A-Z])", r"\1_\2", s).lower()


class Field:
    def __init__(self, msg_type, array_len, name, comment, line):
        self.msg_type = msg_type
        self.array_len = array_len  # None for scalars
        self.name = name
        self.comment = comment
        self.line = line
        self.nested = None  # Message, for nested types


class Message:
    def __init__(self, path):
        self.path = path
        self.file_stem = os.path.splitext(os.path.basename(path))[0]
        self.name = snake_case(self.file_stem)
        self.fields = []
        self.constants = []  # (type, name, value, comment)
        self.topics = []
        self.queue_length = 1
        self.comment_lines = []
        self.size = 0
        self.align = 1
        self.ordered = []  # fields in layout order
        self.padding = 0


def parse_msg(path):
    msg = Message(path)
    if not re.match(r"^[A-Z][A-Za-z0-9]*$", msg.file_stem):
        raise MsgError(path, 1, f"message file name '{msg.file_stem}' must be CamelCase (e.g. VehicleStatus.msg)")
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    seen = set()
    header_comments = True
    for lineno, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            body = line[1:].strip()
            if body.startswith("TOPICS"):
                names = body.split()[1:]
                if not names:
                    raise MsgError(path, lineno, "'# TOPICS' needs at least one topic name")
                for t in names:
                    if not NAME_RE.match(t):
                        raise MsgError(path, lineno, f"topic name '{t}' must be snake_case")
                    if t in msg.topics:
                        raise MsgError(path, lineno, f"topic '{t}' listed twice")
                    msg.topics.append(t)
            elif header_comments:
                msg.comment_lines.append(body)
            continue
        header_comments = False
        comment = ""
        if "#" in line:
            line, comment = line.split("#", 1)
            line, comment = line.strip(), comment.strip()
        if "=" in line:
            lhs, value = (s.strip() for s in line.split("=", 1))
            parts = lhs.split()
            if len(parts) != 2:
                raise MsgError(path, lineno, f"constant needs 'type NAME = value', got '{raw.strip()}'")
            ctype, cname = parts
            if ctype not in PRIMITIVES:
                raise MsgError(path, lineno, f"unknown constant type '{ctype}'")
            if not CONST_RE.match(cname):
                raise MsgError(path, lineno, f"constant name '{cname}' must be UPPER_CASE")
            if cname in seen:
                raise MsgError(path, lineno, f"'{cname}' defined twice")
            if cname.lower() in IDL_KEYWORDS:
                raise MsgError(path, lineno, f"'{cname}' is an IDL keyword: it cannot go on DDS, rename it")
            seen.add(cname)
            try:
                num = int(value, 0) if ctype in INTEGER_TYPES and ctype not in ("bool",) else None
            except ValueError:
                raise MsgError(path, lineno, f"value '{value}' is not a valid {ctype}")
            if ctype == "bool":
                if value not in ("true", "false", "0", "1"):
                    raise MsgError(path, lineno, f"value '{value}' is not a valid bool")
                value = "true" if value in ("true", "1") else "false"
            elif num is None:
                try:
                    float(value)
                except ValueError:
                    raise MsgError(path, lineno, f"value '{value}' is not a valid {ctype}")
            if cname == "ORB_QUEUE_LENGTH":
                if num is None or not (1 <= num <= MAX_QUEUE):
                    raise MsgError(path, lineno, f"ORB_QUEUE_LENGTH must be an integer in 1..{MAX_QUEUE}")
                if num & (num - 1):
                    raise MsgError(path, lineno, "ORB_QUEUE_LENGTH must be a power of two")
                msg.queue_length = num
            msg.constants.append((ctype, cname, value, comment))
            continue
        parts = line.split()
        if len(parts) != 2:
            raise MsgError(path, lineno, f"field needs 'type name', got '{raw.strip()}'")
        tspec, fname = parts
        m = TYPE_RE.match(tspec)
        if not m:
            raise MsgError(path, lineno, f"malformed type '{tspec}'")
        ftype, alen = m.group(1), m.group(2)
        if alen is not None:
            alen = int(alen)
            if alen < 1:
                raise MsgError(path, lineno, "array length must be at least 1")
        if not NAME_RE.match(fname):
            raise MsgError(path, lineno, f"field name '{fname}' must be snake_case")
        if fname.startswith("_"):
            raise MsgError(path, lineno, "field names starting with '_' are reserved for padding")
        if fname in seen:
            raise MsgError(path, lineno, f"'{fname}' defined twice")
        if fname in IDL_KEYWORDS:
            raise MsgError(path, lineno, f"'{fname}' is an IDL keyword: it cannot go on DDS, rename it")
        seen.add(fname)
        if ftype not in PRIMITIVES and not re.match(r"^[A-Z][A-Za-z0-9]*$", ftype):
            raise MsgError(path, lineno, f"unknown type '{ftype}' (primitives: {', '.join(sorted(PRIMITIVES))}; nested messages are CamelCase)")
        msg.fields.append(Field(ftype, alen, fname, comment, lineno))
    if not msg.fields or msg.fields[0].name != "timestamp" or msg.fields[0].msg_type != "uint64" or msg.fields[0].array_len is not None:
        line = msg.fields[0].line if msg.fields else 1
        raise MsgError(path, line, "the first field must be 'uint64 timestamp' (time of publication, us)")
    if not msg.topics:
        msg.topics = [msg.name]
    return msg


def resolve(messages):
    by_stem = {m.file_stem: m for m in messages}
    topic_owner = {}
    for m in messages:
        for t in m.topics:
            if t in topic_owner:
                raise MsgError(m.path, 1, f"topic '{t}' is already declared by {topic_owner[t].path}")
            topic_owner[t] = m
    state = {}

    def layout(m, stack):
        if state.get(m.file_stem) == "done":
            return
        if m.file_stem in stack:
            raise MsgError(m.path, 1, f"nested message cycle: {' -> '.join(stack + [m.file_stem])}")
        for f in m.fields:
            if f.msg_type not in PRIMITIVES:
                nested = by_stem.get(f.msg_type)
                if nested is None:
                    raise MsgError(m.path, f.line, f"unknown type '{f.msg_type}': no msg/{f.msg_type}.msg")
                layout(nested, stack + [m.file_stem])
                f.nested = nested

        def align_of(f):
            return f.nested.align if f.nested else PRIMITIVES[f.msg_type][2]

        def size_of(f):
            one = f.nested.size if f.nested else PRIMITIVES[f.msg_type][2]
            return one * (f.array_len or 1)

        # Stable sort by alignment: no holes between fields; timestamp stays first.
        m.ordered = sorted(m.fields, key=lambda f: -align_of(f))
        m.align = max(align_of(f) for f in m.fields)
        size = sum(size_of(f) for f in m.fields)
        m.padding = (-size) % m.align
        m.size = size + m.padding
        state[m.file_stem] = "done"

    for m in messages:
        layout(m, [])


def cpp_type(f):
    return f"{f.nested.name}_s" if f.nested else PRIMITIVES[f.msg_type][0]


def ulog_fields(m):
    parts = []
    for f in m.ordered:
        t = f.nested.name if f.nested else PRIMITIVES[f.msg_type][1]
        if f.array_len:
            t += f"[{f.array_len}]"
        parts.append(f"{t} {f.name};")
    if m.padding:
        parts.append(f"uint8_t[{m.padding}] _padding0;")
    return "".join(parts)


def const_literal(ctype, value):
    if ctype == "float32":
        v = value if any(c in value for c in ".eE") else value + ".0"
        return v + "f"
    if ctype in ("uint64",):
        return value + "ULL"
    if ctype in ("int64",):
        return value + "LL"
    if ctype in ("uint32",):
        return value + "U"
    return value


def emit_header(m):
    out = []
    out.append("// Generated by Tools/msg/generate_msgs.py from " + os.path.basename(m.path) + ". Do not edit.")
    out.append("#pragma once")
    out.append("")
    out.append("#include <cstdint>")
    out.append("")
    out.append("#include \"uorb/orb_metadata.hpp\"")
    nested = sorted({f.nested.name for f in m.fields if f.nested})
    for n in nested:
        out.append(f"#include \"uorb/topics/{n}.hpp\"")
    out.append("")
    for c in m.comment_lines:
        out.append(f"// {c}" if c else "//")
    out.append(f"struct {m.name}_s {{")
    for ctype, cname, value, comment in m.constants:
        tail = f"  // {comment}" if comment else ""
        out.append(f"  static constexpr {PRIMITIVES[ctype][0]} {cname} = {const_literal(ctype, value)};{tail}")
    if m.constants:
        out.append("")
    for f in m.ordered:
        arr = f"[{f.array_len}]" if f.array_len else ""
        tail = f"  // {f.comment}" if f.comment else ""
        out.append(f"  {cpp_type(f)} {f.name}{arr};{tail}")
    if m.padding:
        out.append(f"  uint8_t _padding0[{m.padding}];  // explicit: the struct has no hidden bytes")
    out.append("};")
    out.append(f"static_assert(sizeof({m.name}_s) == {m.size}, \"{m.name}_s layout differs from the generator's\");")
    out.append("")
    for t in m.topics:
        out.append(f"ORB_DECLARE({t});")
    out.append("")
    return "\n".join(out)


def emit_topics(messages, out_dir):
    topics = sorted((t, m) for m in messages for t in m.topics)
    hdr = ["// Generated by Tools/msg/generate_msgs.py. Do not edit.", "#pragma once", "", "#include <cstddef>",
           "#include <cstdint>", "", "#include \"uorb/orb_metadata.hpp\"", "", "namespace uORB {", "",
           f"inline constexpr size_t kTopicCount = {len(topics)};", "",
           "// Every topic of the image, by id (alphabetical, so ids are stable for a given msg/ set).",
           "const orb_metadata *const *topics();", "",
           "// Topic by name, or nullptr.", "const orb_metadata *topic_by_name(const char *name);", "",
           "// The metadata of a message by its message (ULog format) name, or nullptr.",
           "const orb_metadata *message_by_name(const char *message_name);", "", "}  // namespace uORB", "",
           "enum class ORB_ID : uint8_t {"]
    for i, (t, m) in enumerate(topics):
        hdr.append(f"  {t} = {i},")
    hdr.append("  INVALID")
    hdr.append("};")
    hdr.append("")
    src = ["// Generated by Tools/msg/generate_msgs.py. Do not edit.", "#include \"uorb/topics/uorb_topics.hpp\"", "",
           "#include <cstring>", ""]
    for m in sorted(messages, key=lambda m: m.name):
        src.append(f"#include \"uorb/topics/{m.name}.hpp\"")
    src.append("")
    for i, (t, m) in enumerate(topics):
        fields = ulog_fields(m)
        src.append(f"const orb_metadata orb_topic_{t} = {{\"{t}\", \"{m.name}\", \"{fields}\", "
                   f"{m.size}, {m.size - m.padding}, {i}, {m.queue_length}}};")
    src.append("")
    src.append("namespace uORB {")
    src.append("namespace {")
    src.append("const orb_metadata *const kTopics[] = {")
    for t, m in topics:
        src.append(f"    &orb_topic_{t},")
    src.append("};")
    src.append("}  // namespace")
    src.append("")
    src.append("const orb_metadata *const *topics() { return kTopics; }")
    src.append("")
    src.append("const orb_metadata *topic_by_name(const char *name) {")
    src.append("  for (const orb_metadata *meta : kTopics) {")
    src.append("    if (std::strcmp(meta->o_name, name) == 0) return meta;")
    src.append("  }")
    src.append("  return nullptr;")
    src.append("}")
    src.append("")
    src.append("const orb_metadata *message_by_name(const char *message_name) {")
    src.append("  for (const orb_metadata *meta : kTopics) {")
    src.append("    if (std::strcmp(meta->o_message, message_name) == 0) return meta;")
    src.append("  }")
    src.append("  return nullptr;")
    src.append("}")
    src.append("")
    src.append("}  // namespace uORB")
    src.append("")
    return "\n".join(hdr), "\n".join(src)


def write_if_changed(path, text):
    try:
        with open(path, encoding="utf-8") as f:
            if f.read() == text:
                return
    except FileNotFoundError:
        pass
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def parse_all(paths):
    messages = [parse_msg(p) for p in sorted(paths)]
    names = {}
    for m in messages:
        if m.name in names:
            raise MsgError(m.path, 1, f"message name '{m.name}' clashes with {names[m.name]}")
        names[m.name] = m.path
    resolve(messages)
    return messages


def write_tree(root, files):
    for rel, text in files.items():
        path = os.path.join(root, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        write_if_changed(path, text)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="output directory (gets uorb/topics/*.hpp and uorb_topics.cpp)")
    ap.add_argument("--px4-msgs", metavar="DIR",
                    help="px4_msgs wire layouts (*.msg) for the DDS outputs; no uORB code is generated for them")
    ap.add_argument("--idl-out", metavar="DIR", help="also write IDL in rosidl layout: DIR/<package>/msg/<Name>.idl")
    ap.add_argument("--dds-out", metavar="DIR", help="also write the DDS type table: DIR/dds_type_table.cpp")
    ap.add_argument("--ros-package", metavar="DIR", help="also write the ROS 2 package DIR/omnindt_msgs")
    ap.add_argument("--version", default="0.0.0", help="package version for the ROS 2 package.xml")
    ap.add_argument("msgs", nargs="+", help=".msg files")
    args = ap.parse_args(argv)
    try:
        messages = parse_all(args.msgs)
        px4 = []
        if args.px4_msgs:
            px4 = parse_all(os.path.join(args.px4_msgs, f) for f in os.listdir(args.px4_msgs) if f.endswith(".msg"))
    except MsgError as e:
        print(e, file=sys.stderr)
        return 1
    except OSError as e:
        print(f"{e.filename}:1: error: {e.strerror}", file=sys.stderr)
        return 1
    topic_dir = os.path.join(args.out, "uorb", "topics")
    os.makedirs(topic_dir, exist_ok=True)
    for m in messages:
        write_if_changed(os.path.join(topic_dir, f"{m.name}.hpp"), emit_header(m))
    hdr, src = emit_topics(messages, args.out)
    write_if_changed(os.path.join(topic_dir, "uorb_topics.hpp"), hdr)
    write_if_changed(os.path.join(args.out, "uorb_topics.cpp"), src)
    if args.idl_out:
        for package, msgs in ((interfaces.OUR_PACKAGE, messages), (interfaces.PX4_PACKAGE, px4)):
            write_tree(args.idl_out, {f"{package}/msg/{m.file_stem}.idl": interfaces.emit_idl(package, m) for m in msgs})
    if args.dds_out:
        write_tree(args.dds_out, {"dds_type_table.cpp": interfaces.emit_type_table(messages, px4)})
    if args.ros_package:
        write_tree(os.path.join(args.ros_package, "omnindt_msgs"),
                   interfaces.emit_ros_package(messages, args.ros_package, args.version))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
