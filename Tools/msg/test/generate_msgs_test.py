"""Tests of Tools/msg/generate_msgs.py: golden output for every field kind, clear errors for
malformed files. Run: python3 -m unittest discover -s Tools/msg/test -p '*_test.py'"""
import os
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
