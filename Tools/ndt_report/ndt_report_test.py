"""Tests of ndt_report on the sample report (the writer's schema, pinned by inspection_test)."""

import csv
import io
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import ndt_report  # noqa: E402

SAMPLE = os.path.join(HERE, "test_data", "sample_report.jsonl")


def run(argv):
    out, err = io.StringIO(), io.StringIO()
    code = ndt_report.main(argv, out=out, err=err)
    return code, out.getvalue(), err.getvalue()


class NdtReportTest(unittest.TestCase):
    def test_csv_has_one_row_per_record_and_no_thickness_for_failures(self):
        code, out, err = run([SAMPLE, "--csv", "-"])
        self.assertEqual(code, 0, err)
        rows = list(csv.DictReader(io.StringIO(out)))
        self.assertEqual(len(rows), 4)
        self.assertEqual(rows[0]["thickness_mean_mm"], "19.01")
        self.assertEqual(rows[0]["ee_position_ned_m[2]"], "-1.4")
        self.assertEqual(rows[2]["status"], "failed")
        self.assertEqual(rows[2]["reason"], "contact_lost")
        self.assertEqual(rows[2]["thickness_mean_mm"], "")
        self.assertEqual(rows[3]["reseats"], "2")

    def test_summary_table_lists_every_measurement_and_totals(self):
        code, out, err = run([SAMPLE])
        self.assertEqual(code, 0, err)
        lines = out.splitlines()
        self.assertTrue(lines[0].startswith("point"))
        self.assertIn("RMSE N", lines[0])
        self.assertIn("19.01 ± 0.020", out)
        self.assertIn("failed: contact_lost", out)
        self.assertIn("failed: no_reading (2 re-seats)", out)
        self.assertIn("4 measurements: 2 ok, 2 failed", out)
        self.assertIn("point 0: 19.02 mm over 2 cycle(s), spread 0.020 mm", out)

    def test_rmse_from_mean_and_std_when_the_record_has_none(self):
        r = {"force_mean_n": 3.4, "force_std_n": 0.3, "force_setpoint_n": 3.5, "force_rmse_n": None}
        self.assertAlmostEqual(ndt_report.force_rmse(r), (0.09 + 0.01) ** 0.5)
        self.assertIsNone(ndt_report.force_rmse({"force_mean_n": None, "force_std_n": 0.1, "force_setpoint_n": 3.5}))

    def test_a_torn_last_line_is_ignored_with_a_note(self):
        with open(SAMPLE, "rb") as f:
            data = f.read()
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "report.jsonl")
            with open(path, "wb") as f:
                f.write(data + data.splitlines()[0][:40])
            code, out, err = run([path, "--csv", os.path.join(d, "out.csv")])
            self.assertEqual(code, 0)
            self.assertIn("partial last line (40 bytes", err)
            self.assertIn("4 measurements", out)
            with open(os.path.join(d, "out.csv")) as f:
                self.assertEqual(len(list(csv.DictReader(f))), 4)

    def test_a_bad_complete_line_is_named_and_fails_the_run(self):
        with open(SAMPLE) as f:
            lines = f.read().splitlines()
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "report.jsonl")
            bad_failed = lines[2].replace('"thickness_mean_mm":null', '"thickness_mean_mm":19.0')
            with open(path, "w") as f:
                f.write("\n".join([lines[0], "{oops", bad_failed, lines[1]]) + "\n")
            code, out, err = run([path])
            self.assertEqual(code, 1)
            self.assertIn(":2:", err)
            self.assertIn(":3: a failed record carries a thickness", err)
            self.assertIn("2 measurements: 2 ok", out)

    def test_runs_as_a_script(self):
        p = subprocess.run([sys.executable, os.path.join(HERE, "ndt_report.py"), SAMPLE], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("4 measurements", p.stdout)
        p = subprocess.run([sys.executable, os.path.join(HERE, "ndt_report.py"), "/nonexistent.jsonl"], capture_output=True, text=True)
        self.assertEqual(p.returncode, 2)


if __name__ == "__main__":
    unittest.main()
