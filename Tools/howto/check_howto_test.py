"""Unit tests of the README how-to checker: it runs what a section says and catches a README
that no longer matches the tree."""
import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import check_howto  # noqa: E402

README = textwrap.dedent("""\
    # project
    ## How to greet
    Write the file:
    ```text file=greeting.txt
    hello
    ```
    ```sh
    grep -q hello greeting.txt
    echo done > out.txt
    ```
    ## How to fail
    ```sh
    false
    ```
    ## Another
    """)


class Sections(unittest.TestCase):
    def test_blocks_stop_at_the_next_section(self):
        blocks = check_howto.section_blocks(README, "How to greet")
        self.assertEqual([info for info, _ in blocks], ["text file=greeting.txt", "sh"])
        self.assertEqual(check_howto.section_blocks(README, "How to fail"), [("sh", "false\n")])

    def test_a_missing_section_is_an_error(self):
        with self.assertRaises(SystemExit):
            check_howto.section_blocks(README, "How to fly")

    def test_indented_blocks_compare_without_their_indent(self):
        self.assertEqual(check_howto.dedent_block("   a\n     b\n"), "a\n  b")


class Runs(unittest.TestCase):
    def run_checker(self, files, section):
        with tempfile.TemporaryDirectory() as root:
            for name, text in files.items():
                with open(os.path.join(root, name), "w") as f:
                    f.write(text)
            os.makedirs(os.path.join(root, "build", "bin"))
            return subprocess.run([sys.executable, os.path.join(HERE, "check_howto.py"), section,
                                   "--root", root, "--binaries", os.path.join(root, "build")],
                                  capture_output=True, text=True)

    def test_a_section_that_does_what_it_says_passes(self):
        r = self.run_checker({"README.md": README, "greeting.txt": "hello\n"}, "How to greet")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("does what it says", r.stdout)

    def test_a_shown_file_that_differs_fails(self):
        r = self.run_checker({"README.md": README, "greeting.txt": "goodbye\n"}, "How to greet")
        self.assertEqual(r.returncode, 1)
        self.assertIn("is not what the file holds", r.stdout)

    def test_a_failing_step_fails(self):
        r = self.run_checker({"README.md": README, "greeting.txt": "hello\n"}, "How to fail")
        self.assertEqual(r.returncode, 1)
        self.assertIn("failed", r.stdout)


if __name__ == "__main__":
    unittest.main()
