"""Tests of Tools/msg/generate_msgs.py: golden output for every field kind, clear errors for
malformed files. Run: python3 -m unittest discover -s Tools/msg/test -p '*_test.py'"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
GENERATOR = os.path.join(HERE, "..", "generate_msgs.py")


def run(msgs, out):
    return subprocess.run([sys.executable, GENERATOR, "--out", out] + msgs, capture_output=True, text=True)


class GoldenTest(unittest.TestCase):
    def test_every_field_kind_matches_golden(self):
        with tempfile.TemporaryDirectory() as out:
            r = run([os.path.join(HERE, "EveryKind.msg"), os.path.join(HERE, "Inner.msg")], out)
            self.assertEqual(r.returncode, 0, r.stderr)
            for name, produced in (("every_kind.hpp", "uorb/topics/every_kind.hpp"),
                                   ("inner.hpp", "uorb/topics/inner.hpp"),
                                   ("uorb_topics.cpp", "uorb_topics.cpp")):
                with open(os.path.join(HERE, "golden", name)) as g, open(os.path.join(out, produced)) as p:
                    self.assertEqual(p.read(), g.read(), f"{name} differs from golden/{name}")

    def test_layout_has_no_holes_and_explicit_padding(self):
        with tempfile.TemporaryDirectory() as out:
            self.assertEqual(run([os.path.join(HERE, "Inner.msg")], out).returncode, 0)
            text = open(os.path.join(out, "uorb_topics.cpp")).read()
            self.assertIn('"uint64_t timestamp;uint16_t a;uint8_t[6] _padding0;", 16, 10,', text)


BAD = {
    # file name -> (content, line, fragment of the message)
    "NoTimestamp.msg": ("uint32 count\n", 1, "first field must be 'uint64 timestamp'"),
    "BadType.msg": ("uint64 timestamp\nflot32 x\n", 2, "unknown type 'flot32'"),
    "Duplicate.msg": ("uint64 timestamp\nuint8 a\nuint8 a\n", 3, "'a' defined twice"),
    "BadQueue.msg": ("uint64 timestamp\nuint8 ORB_QUEUE_LENGTH = 3\n", 2, "power of two"),
    "BadConst.msg": ("uint64 timestamp\nuint8 MODE = abc\n", 2, "not a valid uint8"),
    "MissingNested.msg": ("uint64 timestamp\nNowhere n\n", 2, "no msg/Nowhere.msg"),
    "BadName.msg": ("uint64 timestamp\nfloat32 Speed\n", 2, "must be snake_case"),
    "BadArray.msg": ("uint64 timestamp\nfloat32[x] v\n", 2, "malformed type"),
    "EmptyTopics.msg": ("uint64 timestamp\n# TOPICS\n", 2, "at least one topic"),
    "Garbage.msg": ("uint64 timestamp\nthis is not a field\n", 2, "field needs 'type name'"),
}


class MalformedTest(unittest.TestCase):
    def test_each_malformed_file_fails_with_file_line_and_reason(self):
        for fname, (content, line, fragment) in BAD.items():
            with self.subTest(fname), tempfile.TemporaryDirectory() as d:
                path = os.path.join(d, fname)
                with open(path, "w") as f:
                    f.write(content)
                r = run([path], os.path.join(d, "out"))
                self.assertEqual(r.returncode, 1)
                self.assertIn(f"{path}:{line}: error:", r.stderr)
                self.assertIn(fragment, r.stderr)

    def test_nested_cycle_is_reported(self):
        with tempfile.TemporaryDirectory() as d:
            for name, other in (("A", "B"), ("B", "A")):
                with open(os.path.join(d, f"{name}.msg"), "w") as f:
                    f.write(f"uint64 timestamp\n{other} other\n")
            r = run([os.path.join(d, "A.msg"), os.path.join(d, "B.msg")], os.path.join(d, "out"))
            self.assertEqual(r.returncode, 1)
            self.assertIn("nested message cycle", r.stderr)

    def test_topic_declared_twice_across_files(self):
        with tempfile.TemporaryDirectory() as d:
            for name in ("One", "Two"):
                with open(os.path.join(d, f"{name}.msg"), "w") as f:
                    f.write("uint64 timestamp\n# TOPICS shared\n")
            r = run([os.path.join(d, "One.msg"), os.path.join(d, "Two.msg")], os.path.join(d, "out"))
            self.assertEqual(r.returncode, 1)
            self.assertIn("already declared", r.stderr)


if __name__ == "__main__":
    unittest.main()


sys.path.insert(0, os.path.join(HERE, ".."))
import interfaces  # noqa: E402
import generate_msgs  # noqa: E402

MSG_DIR = os.environ.get("OMNINDT_MSG_DIR", os.path.join(HERE, "..", "..", "..", "msg"))


class TypeHashTest(unittest.TestCase):
    """RIHS01 against hashes that rosidl published for standard messages."""

    def test_std_msgs_and_builtin_interfaces(self):
        ft = interfaces.field_type
        cases = {
            "std_msgs/msg/String": ([("data", ft("STRING"))], [],
                                    "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"),
            "std_msgs/msg/Int32": ([("data", ft("INT32"))], [],
                                   "RIHS01_b6578ded3c58c626cfe8d1a6fb6e04f706f97e9f03d2727c9ff4e74b1cef0deb"),
            "std_msgs/msg/Float64": ([("data", ft("DOUBLE"))], [],
                                     "RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a"),
            "builtin_interfaces/msg/Time": ([("sec", ft("INT32")), ("nanosec", ft("UINT32"))], [],
                                            "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197"),
        }
        time_fields = cases["builtin_interfaces/msg/Time"][0]
        cases["std_msgs/msg/Header"] = (
            [("stamp", ft("NESTED_TYPE", nested_type_name="builtin_interfaces/msg/Time")), ("frame_id", ft("STRING"))],
            [("builtin_interfaces/msg/Time", time_fields)],
            "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01")
        for name, (fields, referenced, expected) in cases.items():
            with self.subTest(name):
                self.assertEqual(interfaces.type_hash(name, fields, referenced), expected)

    def test_px4_vehicle_odometry_from_our_wire_layout(self):
        # The hash rosidl generated for px4_msgs/msg/VehicleOdometry (same 13 fields since 1.14).
        msgs = generate_msgs.parse_all([os.path.join(MSG_DIR, "px4_msgs", "VehicleOdometry.msg")])
        self.assertEqual(interfaces.message_hash("px4_msgs", msgs[0]),
                         "RIHS01_4295b96ad312084aa35c84bdcec65ba2f57eb4f6a293d57d52d95acbe99ff817")

    def test_nested_types_are_referenced(self):
        msgs = generate_msgs.parse_all([os.path.join(HERE, "EveryKind.msg"), os.path.join(HERE, "Inner.msg")])
        every = next(m for m in msgs if m.file_stem == "EveryKind")
        ft = interfaces.field_type
        inner = [("timestamp", ft("UINT64")), ("a", ft("UINT16"))]
        fields = [("timestamp", ft("UINT64")), ("flag", ft("BOOLEAN")), ("letter", ft("UINT8")), ("i8", ft("INT8")),
                  ("u8", ft("UINT8")), ("i16", ft("INT16")), ("u16", ft("UINT16")), ("i32", ft("INT32")),
                  ("u32", ft("UINT32")), ("i64", ft("INT64")), ("f32", ft("FLOAT")), ("f64", ft("DOUBLE")),
                  ("vec", ft("FLOAT", 3)), ("inner", ft("NESTED_TYPE", 0, "omnindt_msgs/msg/Inner")),
                  ("inners", ft("NESTED_TYPE", 2, "omnindt_msgs/msg/Inner"))]
        self.assertEqual(interfaces.message_hash("omnindt_msgs", every),
                         interfaces.type_hash("omnindt_msgs/msg/EveryKind", fields, [("omnindt_msgs/msg/Inner", inner)]))
        self.assertEqual(interfaces.field_type("NESTED_TYPE", 2)["type_id"], 49)
        self.assertEqual(interfaces.field_type("FLOAT", 3)["type_id"], 58)


class IdlTest(unittest.TestCase):
    def test_idl_keeps_declaration_order_and_ros_names(self):
        msgs = generate_msgs.parse_all([os.path.join(HERE, "EveryKind.msg"), os.path.join(HERE, "Inner.msg")])
        every = next(m for m in msgs if m.file_stem == "EveryKind")
        idl = interfaces.emit_idl("omnindt_msgs", every)
        self.assertIn('#include "omnindt_msgs/msg/Inner.idl"', idl)
        self.assertIn("module omnindt_msgs {\n  module msg {\n    module EveryKind_Constants {", idl)
        self.assertIn("const float GAIN = 0.5;", idl)
        body = idl[idl.index("struct EveryKind"):]
        order = [line.strip().split()[1].rstrip(";").split("[")[0] for line in body.splitlines()[1:] if line.startswith("      ")]
        self.assertEqual(order, [f.name for f in every.fields])
        self.assertIn("boolean flag;", body)
        self.assertIn("uint8 letter;", body)  # rosidl maps char to uint8
        self.assertIn("float vec[3];", body)
        self.assertIn("omnindt_msgs::msg::Inner inners[2];", body)

    def test_idl_keywords_are_refused_with_the_line(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "Kw.msg")
            with open(path, "w") as f:
                f.write("uint64 timestamp\nuint32 sequence\n")
            r = run([path], os.path.join(d, "out"))
            self.assertEqual(r.returncode, 1)
            self.assertIn(f"{path}:2: error: 'sequence' is an IDL keyword", r.stderr)


ROS_FIELD_RE = re.compile(r"^(?!.*__)(?!.*_$)[a-z][a-z0-9_]*$")
ROS_CONST_RE = re.compile(r"^[A-Z](?!.*__)[A-Z0-9_]*(?<!_)$")
ROS_TYPES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
             "int64", "uint64", "string", "wstring"}


class RosPackageTest(unittest.TestCase):
    """The generated ROS 2 package (build/ros2/omnindt_msgs), checked against rosidl's rules
    without ROS installed: package.xml, the interface list, and every .msg line."""

    def package(self):
        path = os.environ.get("OMNINDT_ROS_PACKAGE")
        if path and os.path.isdir(path):
            return path, None
        tmp = tempfile.TemporaryDirectory()
        msgs = sorted(os.path.join(MSG_DIR, f) for f in os.listdir(MSG_DIR) if f.endswith(".msg"))
        r = subprocess.run([sys.executable, GENERATOR, "--out", os.path.join(tmp.name, "gen"),
                            "--ros-package", tmp.name] + msgs, capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        return os.path.join(tmp.name, "omnindt_msgs"), tmp

    def test_package_is_a_rosidl_interface_package(self):
        import xml.etree.ElementTree as ET
        path, _tmp = self.package()
        root = ET.parse(os.path.join(path, "package.xml")).getroot()
        self.assertEqual(root.get("format"), "3")
        self.assertEqual(root.findtext("name"), "omnindt_msgs")
        self.assertEqual(root.findtext("member_of_group"), "rosidl_interface_packages")
        self.assertIn("rosidl_default_generators", [e.text for e in root.findall("buildtool_depend")])
        cmake = open(os.path.join(path, "CMakeLists.txt")).read()
        listed = re.findall(r'"msg/(\w+)\.msg"', cmake)
        on_disk = sorted(f[:-4] for f in os.listdir(os.path.join(path, "msg")))
        self.assertEqual(sorted(listed), on_disk)
        self.assertIn("NdtMissionStatus", listed)
        self.assertIn("rosidl_generate_interfaces(${PROJECT_NAME}", cmake)

    def test_every_msg_line_follows_rosidl_rules(self):
        path, _tmp = self.package()
        for fname in sorted(os.listdir(os.path.join(path, "msg"))):
            with open(os.path.join(path, "msg", fname)) as f:
                for n, raw in enumerate(f, 1):
                    line = raw.split("#", 1)[0].strip()
                    if not line:
                        continue
                    with self.subTest(f"{fname}:{n}"):
                        if "=" in line:
                            lhs, _ = line.split("=", 1)
                            ctype, cname = lhs.split()
                            self.assertIn(ctype, ROS_TYPES)
                            self.assertRegex(cname, ROS_CONST_RE)
                        else:
                            ftype, fname_ = line.split()
                            base = ftype.split("[")[0]
                            self.assertTrue(base in ROS_TYPES or re.match(r"^[A-Z][A-Za-z0-9]*$", base), ftype)
                            self.assertRegex(fname_, ROS_FIELD_RE)
