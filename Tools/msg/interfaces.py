"""The DDS / ROS 2 side of the message contract, from the same parsed msg/*.msg as the uORB code.

- IDL in rosidl layout (<out>/<package>/msg/<Name>.idl), in .msg declaration order, which is the
  order CDR serialises (the uORB struct is ordered by alignment instead).
- The ROS 2 type hash (RIHS01, REP-2011): SHA-256 of the canonical JSON of the type description,
  exactly as rosidl_generator_type_description computes it (default values removed, separators
  ', ' and ': ', keys in insertion order, referenced types sorted by name).
- The C++ type table the DDS bridge serialises with (lib/dds/TypeDescriptor.hpp): every field in
  declaration order with its kind, array length and offset in the uORB struct.
- A ROS 2 package folder (package.xml, CMakeLists.txt, msg/*.msg) that colcon builds as
  omnindt_msgs, so ROS 2 nodes get the same types (and the same hashes) as the bridge.

Only the Python standard library is used.
"""
import hashlib
import json
import os

# .msg primitive -> (IDL type, FieldType.msg name stem, fastdds FieldKind in lib/dds/TypeDescriptor.hpp)
# rosidl maps the .msg 'char' to uint8 and 'byte' to octet; the wire bytes are the same either way.
MSG_TO_IDL = {
    "bool": ("boolean", "BOOLEAN", "Bool"),
    "char": ("uint8", "UINT8", "Char"),
    "byte": ("octet", "BYTE", "Byte"),
    "int8": ("int8", "INT8", "Int8"),
    "uint8": ("uint8", "UINT8", "UInt8"),
    "int16": ("int16", "INT16", "Int16"),
    "uint16": ("uint16", "UINT16", "UInt16"),
    "int32": ("int32", "INT32", "Int32"),
    "uint32": ("uint32", "UINT32", "UInt32"),
    "int64": ("int64", "INT64", "Int64"),
    "uint64": ("uint64", "UINT64", "UInt64"),
    "float32": ("float", "FLOAT", "Float32"),
    "float64": ("double", "DOUBLE", "Float64"),
}

# type_description_interfaces/msg/FieldType.msg (the ids rosidl hashes).
FIELD_TYPE_ID = {
    "NESTED_TYPE": 1, "INT8": 2, "UINT8": 3, "INT16": 4, "UINT16": 5, "INT32": 6, "UINT32": 7,
    "INT64": 8, "UINT64": 9, "FLOAT": 10, "DOUBLE": 11, "LONG_DOUBLE": 12, "CHAR": 13, "WCHAR": 14,
    "BOOLEAN": 15, "BYTE": 16, "STRING": 17, "WSTRING": 18, "FIXED_STRING": 19, "FIXED_WSTRING": 20,
    "BOUNDED_STRING": 21, "BOUNDED_WSTRING": 22,
}
ARRAY_OFFSET = 48               # FIELD_TYPE_<T>_ARRAY = <T> + 48
BOUNDED_SEQUENCE_OFFSET = 96
UNBOUNDED_SEQUENCE_OFFSET = 144

PX4_PACKAGE = "px4_msgs"
OUR_PACKAGE = "omnindt_msgs"


# ---------------------------------------------------------------------------- type hash (RIHS01)

def field_type(type_stem, capacity=0, nested_type_name="", string_capacity=0, sequence=None):
    """One FieldType as rosidl serialises it. type_stem: 'UINT8', 'STRING', 'NESTED_TYPE', ...
    capacity > 0 makes it a fixed array; sequence='bounded'|'unbounded' a sequence."""
    type_id = FIELD_TYPE_ID[type_stem]
    if sequence == "bounded":
        type_id += BOUNDED_SEQUENCE_OFFSET
    elif sequence == "unbounded":
        type_id += UNBOUNDED_SEQUENCE_OFFSET
        capacity = 0
    elif capacity:
        type_id += ARRAY_OFFSET
    return {"type_id": type_id, "capacity": capacity, "string_capacity": string_capacity,
            "nested_type_name": nested_type_name}


def type_hash(type_name, fields, referenced=()):
    """RIHS01 string of a type. fields: [(name, field_type(...))]; referenced: the full list of
    (type_name, fields) of every type it uses, directly or not."""
    def individual(name, flds):
        return {"type_name": name, "fields": [{"name": n, "type": t} for n, t in flds]}
    description = {
        "type_description": individual(type_name, fields),
        "referenced_type_descriptions": [individual(n, f) for n, f in sorted(referenced, key=lambda r: r[0])],
    }
    text = json.dumps(description, skipkeys=False, ensure_ascii=True, check_circular=True, allow_nan=False,
                      indent=None, separators=(", ", ": "), sort_keys=False)
    return "RIHS01_" + hashlib.sha256(text.encode("utf-8")).hexdigest()


def ros_type_name(package, msg):
    return f"{package}/msg/{msg.file_stem}"


def hash_fields(package, msg):
    out = []
    for f in msg.fields:
        if f.nested:
            out.append((f.name, field_type("NESTED_TYPE", f.array_len or 0, ros_type_name(package, f.nested))))
        else:
            out.append((f.name, field_type(MSG_TO_IDL[f.msg_type][1], f.array_len or 0)))
    return out


def message_hash(package, msg):
    referenced, stack = {}, [f.nested for f in msg.fields if f.nested]
    while stack:
        n = stack.pop()
        name = ros_type_name(package, n)
        if name not in referenced:
            referenced[name] = hash_fields(package, n)
            stack.extend(f.nested for f in n.fields if f.nested)
    return type_hash(ros_type_name(package, msg), hash_fields(package, msg), referenced.items())


# ---------------------------------------------------------------------------- IDL

def idl_constant(ctype, value):
    if ctype == "bool":
        return "TRUE" if value == "true" else "FALSE"
    return value


def emit_idl(package, msg):
    out = [f"// Generated by Tools/msg/generate_msgs.py from {os.path.basename(msg.path)}. Do not edit.",
           f"// {package}/msg/{msg.file_stem}: fields in declaration order (the order CDR serialises)."]
    for n in sorted({f.nested.file_stem for f in msg.fields if f.nested}):
        out.append(f'#include "{package}/msg/{n}.idl"')
    out += ["", f"module {package} {{", "  module msg {"]
    constants = [c for c in msg.constants]
    if constants:
        out.append(f"    module {msg.file_stem}_Constants {{")
        for ctype, cname, value, _ in constants:
            out.append(f"      const {MSG_TO_IDL[ctype][0]} {cname} = {idl_constant(ctype, value)};")
        out.append("    };")
    out.append(f"    struct {msg.file_stem} {{")
    for f in msg.fields:
        t = f"{package}::msg::{f.nested.file_stem}" if f.nested else MSG_TO_IDL[f.msg_type][0]
        arr = f"[{f.array_len}]" if f.array_len else ""
        out.append(f"      {t} {f.name}{arr};")
    out += ["    };", "  };", "};", ""]
    return "\n".join(out)


# ---------------------------------------------------------------------------- C++ type table

def cpp_ident(package, msg):
    return f"k{package}_{msg.file_stem}"


def emit_type_table(ours, px4):
    """lib/dds/TypeDescriptor.hpp's table: our messages (with uORB offsets) and px4_msgs wire types."""
    src = ["// Generated by Tools/msg/generate_msgs.py. Do not edit.",
           "// Every DDS type the bridge can put on the wire: omnindt_msgs (from msg/*.msg, with the",
           "// offsets of the uORB struct) and px4_msgs (wire layouts from msg/px4_msgs, no uORB struct).",
           "#include <cstddef>", "", '#include "dds/TypeDescriptor.hpp"']
    for m in sorted(ours, key=lambda m: m.name):
        src.append(f'#include "uorb/topics/{m.name}.hpp"')
    src += ["", "namespace omnindt::dds {", "namespace {", ""]
    # Declarations first: nested types may refer to each other in any order.
    for package, msgs in ((OUR_PACKAGE, ours), (PX4_PACKAGE, px4)):
        for m in msgs:
            src.append(f"extern const MessageDesc {cpp_ident(package, m)};")
    src.append("")
    for package, msgs in ((OUR_PACKAGE, ours), (PX4_PACKAGE, px4)):
        for m in msgs:
            ident = cpp_ident(package, m)
            src.append(f"const FieldDesc {ident}_fields[] = {{")
            for f in m.fields:
                kind = "Nested" if f.nested else MSG_TO_IDL[f.msg_type][2]
                offset = f"offsetof({m.name}_s, {f.name})" if package == OUR_PACKAGE else "kNoOffset"
                nested = f"&{cpp_ident(package, f.nested)}" if f.nested else "nullptr"
                src.append(f'    {{"{f.name}", FieldKind::{kind}, {f.array_len or 0}, {offset}, {nested}}},')
            src.append("};")
            size = f"sizeof({m.name}_s)" if package == OUR_PACKAGE else "0"
            uorb = f'"{m.name}"' if package == OUR_PACKAGE else "nullptr"
            src.append(f'const MessageDesc {ident}{{"{package}", "{m.file_stem}", "{package}/msg/{m.file_stem}", '
                       f'"{package}::msg::dds_::{m.file_stem}_", "{message_hash(package, m)}", {ident}_fields, '
                       f'{len(m.fields)}, {size}, {uorb}}};')
            src.append("")
    src.append("const MessageDesc *const kAll[] = {")
    for package, msgs in ((OUR_PACKAGE, ours), (PX4_PACKAGE, px4)):
        for m in msgs:
            src.append(f"    &{cpp_ident(package, m)},")
    src += ["};", "", "}  // namespace", "",
            "std::span<const MessageDesc *const> all_messages() { return kAll; }", "",
            "}  // namespace omnindt::dds", ""]
    return "\n".join(src)


# ---------------------------------------------------------------------------- ROS 2 package

PACKAGE_XML = """<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Generated by Tools/msg/generate_msgs.py from omnindt's msg/. Do not edit: rebuild omnindt. -->
<package format="3">
  <name>omnindt_msgs</name>
  <version>{version}</version>
  <description>omnindt vehicle messages (uORB topics of the omnindt flight stack), as its DDS bridge puts them on the wire</description>
  <maintainer email="omnindt@example.invalid">omnindt</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
"""

PACKAGE_CMAKE = """# Generated by Tools/msg/generate_msgs.py from omnindt's msg/. Do not edit: rebuild omnindt.
cmake_minimum_required(VERSION 3.8)
project(omnindt_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${{PROJECT_NAME}}
{files}
)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
"""


def emit_ros_package(msgs, out_dir, version):
    """Writes <out_dir>/omnindt_msgs; returns {relative path: text}."""
    files = {"package.xml": PACKAGE_XML.format(version=version)}
    files["CMakeLists.txt"] = PACKAGE_CMAKE.format(
        files="\n".join(f'  "msg/{m.file_stem}.msg"' for m in sorted(msgs, key=lambda m: m.file_stem)))
    for m in msgs:
        with open(m.path, encoding="utf-8") as f:
            files[f"msg/{m.file_stem}.msg"] = f.read()
    return files
