#!/usr/bin/env python3
"""Generates the typed parameter table from every module.yaml (PX4's module.yaml format).

Each module declares its parameters beside its code:

  module_name: tilt_allocator
  param_prefix: TA_
  parameters:
    - group: Tilt allocation
      definitions:
        TA_SRV_RATE:
          description:
            short: Tilt servo rate limit
            long: Largest tilt angle change per second the allocator commands.
          type: float          # int32 | float | bool
          default: 3.1416
          min: 0.1
          max: 20.0
          unit: rad/s
          decimal: 3            # optional, digits shown by `param show`
          reboot_required: false  # optional

Names are at most 16 characters, upper case, and start with the module's param_prefix.
Errors are reported as `file: NAME: what` with exit code 1, which fails the build.
"""
import argparse
import os
import re
import sys

try:
    import yaml
except ImportError:  # pragma: no cover - setup.sh installs python3-yaml
    print("error: PyYAML is missing: run Tools/setup.sh (installs python3-yaml)", file=sys.stderr)
    sys.exit(1)

NAME_RE = re.compile(r"^[A-Z][A-Z0-9_]*$")
TYPES = {"int32": "Int32", "float": "Float", "bool": "Bool"}
INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1


class ParamError(Exception):
    pass


def c_string(text):
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ").strip() + '"'


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f)
    except yaml.YAMLError as e:
        raise ParamError(f"{path}: not valid YAML: {e}")
    if not isinstance(doc, dict):
        raise ParamError(f"{path}: expected a mapping with module_name and parameters")
    module = doc.get("module_name")
    prefix = doc.get("param_prefix")
    if not module or not isinstance(module, str):
        raise ParamError(f"{path}: missing module_name")
    if not prefix or not isinstance(prefix, str) or not NAME_RE.match(prefix.rstrip("_") or "X"):
        raise ParamError(f"{path}: missing or invalid param_prefix (e.g. 'TA_')")
    out = []
    groups = doc.get("parameters") or []
    if not isinstance(groups, list):
        raise ParamError(f"{path}: 'parameters' must be a list of groups")
    for group in groups:
        gname = group.get("group", module)
        defs = group.get("definitions") or {}
        for name, d in defs.items():
            out.append(check(path, module, prefix, gname, name, d))
    return out


def as_number(v):
    # PyYAML follows YAML 1.1, where 1.0e6 (no exponent sign) is a string: accept it as a number.
    if isinstance(v, str):
        try:
            return float(v)
        except ValueError:
            return v
    return v


def check(path, module, prefix, group, name, d):
    where = f"{path}: {name}"
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise ParamError(f"{where}: name must be upper case letters, digits and '_'")
    if len(name) > 16:
        raise ParamError(f"{where}: name is {len(name)} characters, at most 16 allowed")
    if not name.startswith(prefix):
        raise ParamError(f"{where}: name must start with the module prefix '{prefix}'")
    if not isinstance(d, dict):
        raise ParamError(f"{where}: definition must be a mapping")
    ptype = d.get("type")
    if ptype not in TYPES:
        raise ParamError(f"{where}: type must be one of {', '.join(TYPES)}, got {ptype!r}")
    desc = d.get("description") or {}
    short = desc.get("short") if isinstance(desc, dict) else None
    if not short:
        raise ParamError(f"{where}: description.short is required")
    long = desc.get("long", "") if isinstance(desc, dict) else ""
    if "default" not in d:
        raise ParamError(f"{where}: default is required")
    default = as_number(d["default"])
    if ptype == "bool":
        if not isinstance(default, bool) and default not in (0, 1):
            raise ParamError(f"{where}: bool default must be true/false")
        default, lo, hi = float(bool(default)), 0.0, 1.0
    else:
        if isinstance(default, bool) or not isinstance(default, (int, float)):
            raise ParamError(f"{where}: default must be a number")
        if ptype == "int32" and not float(default).is_integer():
            raise ParamError(f"{where}: int32 default must be an integer")
        lo = as_number(d.get("min", INT32_MIN if ptype == "int32" else -3.4e38))
        hi = as_number(d.get("max", INT32_MAX if ptype == "int32" else 3.4e38))
        for label, v in (("min", lo), ("max", hi)):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ParamError(f"{where}: {label} must be a number")
        if lo > hi:
            raise ParamError(f"{where}: min {lo} is above max {hi}")
        if not (lo <= default <= hi):
            raise ParamError(f"{where}: default {default} outside [{lo}, {hi}]")
        if ptype == "int32" and not (INT32_MIN <= lo and hi <= INT32_MAX):
            raise ParamError(f"{where}: int32 range exceeds 32 bits")
    return {
        "name": name, "type": ptype, "default": float(default), "min": float(lo), "max": float(hi),
        "unit": str(d.get("unit", "")), "short": str(short), "long": str(long), "group": str(group),
        "module": module, "reboot": bool(d.get("reboot_required", False)), "decimal": int(d.get("decimal", 3)),
    }


def num(v):
    return repr(float(v))


def emit(params):
    hdr = ["// Generated by Tools/params/generate_params.py from the module.yaml files. Do not edit.",
           "#pragma once", "", "#include <cstddef>", "#include <cstdint>", "", "namespace omnindt {", "",
           "enum class ParamType : uint8_t { Int32, Float, Bool };", "",
           "// Every parameter of the image, by index into the table.", "enum class params : uint16_t {"]
    for p in params:
        hdr.append(f"  {p['name']},")
    hdr += ["};", "", f"inline constexpr size_t kParamCount = {len(params)};", "",
            "inline constexpr ParamType kParamTypes[kParamCount] = {"]
    for p in params:
        hdr.append(f"    ParamType::{TYPES[p['type']]},  // {p['name']}")
    hdr += ["};", "", "constexpr ParamType param_type(params p) { return kParamTypes[static_cast<size_t>(p)]; }", "",
            "struct ParamInfo {", "  const char *name;", "  ParamType type;", "  double default_value;",
            "  double min;", "  double max;", "  const char *unit;", "  const char *short_description;",
            "  const char *long_description;", "  const char *group;", "  const char *module;",
            "  bool reboot_required;", "  int decimal;", "};", "",
            "// Metadata of parameter i (0 <= i < kParamCount).", "const ParamInfo &param_info(size_t i);", "",
            "}  // namespace omnindt", ""]
    src = ["// Generated by Tools/params/generate_params.py. Do not edit.", "#include \"parameters/param_table.hpp\"",
           "", "namespace omnindt {", "namespace {", "const ParamInfo kParams[kParamCount] = {"]
    for p in params:
        src.append(f"    {{{c_string(p['name'])}, ParamType::{TYPES[p['type']]}, {num(p['default'])}, {num(p['min'])}, "
                   f"{num(p['max'])}, {c_string(p['unit'])}, {c_string(p['short'])}, {c_string(p['long'])}, "
                   f"{c_string(p['group'])}, {c_string(p['module'])}, {'true' if p['reboot'] else 'false'}, "
                   f"{p['decimal']}}},")
    src += ["};", "}  // namespace", "", "const ParamInfo &param_info(size_t i) { return kParams[i]; }", "",
            "}  // namespace omnindt", ""]
    return "\n".join(hdr), "\n".join(src)


def write_if_changed(path, text):
    try:
        with open(path, encoding="utf-8") as f:
            if f.read() == text:
                return
    except FileNotFoundError:
        pass
    with open(path + ".tmp", "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def main(argv):
    ap = argparse.ArgumentParser(description="generate the parameter table")
    ap.add_argument("--out", required=True)
    ap.add_argument("yaml", nargs="+")
    args = ap.parse_args(argv)
    try:
        params = []
        seen = {}
        for path in sorted(args.yaml):
            for p in load(path):
                if p["name"] in seen:
                    raise ParamError(f"{path}: {p['name']}: already declared in {seen[p['name']]}")
                seen[p["name"]] = path
                params.append(p)
    except ParamError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    params.sort(key=lambda p: p["name"])
    os.makedirs(os.path.join(args.out, "parameters"), exist_ok=True)
    hdr, src = emit(params)
    write_if_changed(os.path.join(args.out, "parameters", "param_table.hpp"), hdr)
    write_if_changed(os.path.join(args.out, "param_table.cpp"), src)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
