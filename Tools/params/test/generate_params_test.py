"""Tests of Tools/params/generate_params.py: a valid file generates, each invalid one fails
with the file, the parameter and the reason."""
import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

GENERATOR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "generate_params.py")

GOOD = """
module_name: demo
param_prefix: DM_
parameters:
  - group: Demo
    definitions:
      DM_GAIN:
        description: {short: A gain, long: Longer text}
        type: float
        default: 0.5
        min: 0
        max: 2
        unit: '1/s'
      DM_MODE:
        description: {short: A mode}
        type: int32
        default: 1
        min: 0
        max: 3
      DM_EN:
        description: {short: Enabled}
        type: bool
        default: true
"""


def definition(body):
    return "module_name: demo\nparam_prefix: DM_\nparameters:\n  - group: G\n    definitions:\n" + textwrap.indent(body, "      ")


BAD = {
    "too long": (definition("DM_ABCDEFGHIJKLMNOP:\n  description: {short: x}\n  type: float\n  default: 0\n"), "at most 16"),
    "prefix": (definition("XX_GAIN:\n  description: {short: x}\n  type: float\n  default: 0\n"), "module prefix"),
    "type": (definition("DM_GAIN:\n  description: {short: x}\n  type: double\n  default: 0\n"), "type must be one of"),
    "range": (definition("DM_GAIN:\n  description: {short: x}\n  type: float\n  default: 5\n  min: 0\n  max: 1\n"), "outside"),
    "int default": (definition("DM_N:\n  description: {short: x}\n  type: int32\n  default: 1.5\n"), "must be an integer"),
    "no short": (definition("DM_N:\n  type: int32\n  default: 1\n"), "description.short"),
    "no default": (definition("DM_N:\n  description: {short: x}\n  type: int32\n"), "default is required"),
    "yaml": ("module_name: [unclosed\n", "not valid YAML"),
}


class GeneratorTest(unittest.TestCase):
    def run_gen(self, text):
        d = tempfile.mkdtemp()
        path = os.path.join(d, "module.yaml")
        with open(path, "w") as f:
            f.write(text)
        r = subprocess.run([sys.executable, GENERATOR, "--out", os.path.join(d, "out"), path],
                           capture_output=True, text=True)
        return r, d, path

    def test_valid_file_generates_a_sorted_typed_table(self):
        r, d, _ = self.run_gen(GOOD)
        self.assertEqual(r.returncode, 0, r.stderr)
        hdr = open(os.path.join(d, "out", "parameters", "param_table.hpp")).read()
        self.assertLess(hdr.index("DM_EN,"), hdr.index("DM_GAIN,"))
        self.assertIn("ParamType::Bool,  // DM_EN", hdr)
        src = open(os.path.join(d, "out", "param_table.cpp")).read()
        self.assertIn('{"DM_GAIN", ParamType::Float, 0.5, 0.0, 2.0, "1/s", "A gain", "Longer text"', src)

    def test_each_invalid_definition_is_refused_with_a_reason(self):
        for label, (text, fragment) in BAD.items():
            with self.subTest(label):
                r, _, path = self.run_gen(text)
                self.assertEqual(r.returncode, 1)
                self.assertIn(path, r.stderr)
                self.assertIn(fragment, r.stderr)


if __name__ == "__main__":
    unittest.main()
