"""Tests of plot_flight and its ULog reader on small logs written here, byte by byte per the spec."""

import csv
import io
import math
import os
import struct
import subprocess
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_flight  # noqa: E402
from ulog import ULog  # noqa: E402

SIZES = {"uint64_t": 8, "float": 4, "uint8_t": 1, "uint32_t": 4, "bool": 1, "uint16_t": 2}
CODES = {"uint64_t": "<Q", "float": "<f", "uint8_t": "<B", "uint32_t": "<I", "bool": "<B", "uint16_t": "<H"}


class LogBuilder:
    """Writes a ULog file: header, flag bits, formats, subscriptions, data, text."""

    def __init__(self):
        self.defs = bytearray(b"ULog\x01\x12\x35\x01" + struct.pack("<Q", 0))
        self.msg("B", bytes(40))
        self.formats = {}
        self.ids = {}
        self.body = bytearray()

    def msg(self, t, payload, body=False):
        out = self.body if body else self.defs
        out += struct.pack("<HB", len(payload), ord(t)) + payload

    def fmt(self, name, fields):
        self.formats[name] = fields
        self.msg("F", f"{name}:{fields}".encode())

    def add(self, topic, multi_id=0):
        msg_id = len(self.ids)
        self.ids[(topic, multi_id)] = msg_id
        self.msg("A", struct.pack("<BH", multi_id, msg_id) + topic.encode(), body=True)

    def encode(self, name, values, top=True):
        out = b""
        for item in self.formats[name].strip(";").split(";"):
            ftype, fname = item.split(" ")
            count = 0
            if "[" in ftype:
                ftype, n = ftype[:-1].split("[")
                count = int(n)
            if fname.startswith("_padding"):
                if not top:  # padding inside a nested struct is logged, trailing padding is not
                    out += bytes(count)
                continue
            if ftype in self.formats:  # nested message: a dict of its fields (or a list of dicts)
                vals = values.get(fname, [{}] * count if count else {})
                for v in (vals if count else [vals]):
                    out += self.encode(ftype, v, top=False)
                continue
            vals = values.get(fname, [0] * count if count else 0)
            for v in (vals if count else [vals]):
                out += struct.pack(CODES[ftype], v)
        return out

    def data(self, topic, values, multi_id=0):
        self.msg("D", struct.pack("<H", self.ids[(topic, multi_id)]) + self.encode(topic, values), body=True)

    def text(self, ts, s):
        self.msg("L", b"6" + struct.pack("<Q", ts) + s.encode(), body=True)

    def write(self, path, cut=0):
        raw = bytes(self.defs + self.body)
        with open(path, "wb") as f:
            f.write(raw[:len(raw) - cut] if cut else raw)


def bare_log(path):
    b = LogBuilder()
    b.fmt("cpuload", "uint64_t timestamp;float load;float ram_usage;float sim_speed;uint8_t[4] _padding0;")
    b.fmt("parameter_update", "uint64_t timestamp;uint32_t instance;uint32_t get_count;uint32_t set_count;"
          "uint32_t changed;bool custom_default;uint8_t[7] _padding0;")
    b.add("parameter_update")
    b.data("parameter_update", {"timestamp": 0})
    b.add("cpuload")
    for i in range(10):
        b.data("cpuload", {"timestamp": 500000 * i, "load": 0.1 * i})
    b.write(path)


def flight_log(path, cut=0):
    b = LogBuilder()
    b.fmt("vehicle_local_position", "uint64_t timestamp;float x;float y;float z;uint8_t[4] _padding0;")
    b.fmt("trajectory_setpoint", "uint64_t timestamp;float[3] position;uint8_t[4] _padding0;")
    b.fmt("arm_joint_state", "uint64_t timestamp;float[5] position;uint8_t[4] _padding0;")
    b.fmt("thickness_sample", "uint64_t timestamp;float thickness;bool valid;uint8_t[3] _padding0;")
    b.fmt("wrench", "float[3] force;float[3] torque;")
    b.fmt("ft_sensor_wrench", "uint64_t timestamp;wrench w;float[3] force;float[3] force_setpoint;")
    b.fmt("tilt_allocator_status", "uint64_t timestamp;float[8] unit_thrust;float[8] unit_angle;"
          "float[12] rotor_thrust;uint8_t unit_count;uint8_t[7] _padding0;")
    b.fmt("actuator_motors", "uint64_t timestamp;float[12] control;")
    for t in ("vehicle_local_position", "trajectory_setpoint", "arm_joint_state", "thickness_sample",
              "ft_sensor_wrench", "tilt_allocator_status", "actuator_motors"):
        b.add(t)
    b.add("actuator_motors", multi_id=1)
    for k in range(200):
        ts = 50000 * k  # 20 Hz for 10 s
        s = ts * 1e-6
        b.data("vehicle_local_position", {"timestamp": ts, "x": math.sin(s), "y": 0.5 * s, "z": -2.0})
        b.data("trajectory_setpoint", {"timestamp": ts, "position": [math.sin(s + 0.1), 0.5 * s, -2.0]})
        b.data("arm_joint_state", {"timestamp": ts, "position": [0.1 * j * s for j in range(5)]})
        contact = (2.0 < s < 4.0) or (6.0 < s < 8.0)
        if k % 10 == 0:
            b.data("thickness_sample", {"timestamp": ts, "thickness": 6.2, "valid": 1})
        b.data("ft_sensor_wrench", {"timestamp": ts, "w": {"torque": [0.5, 0, 0]}, "force": [0, 0, 9.5 if contact else 0.0],
                                    "force_setpoint": [0, 0, 10.0 if contact else 0.0]})
        b.data("tilt_allocator_status", {"timestamp": ts, "unit_thrust": [15.0] * 4 + [0.0] * 4,
                                         "unit_angle": [0.1 * math.sin(s)] * 4 + [0.0] * 4,
                                         "rotor_thrust": [7.5] * 8 + [0.0] * 4, "unit_count": 4})
        b.data("actuator_motors", {"timestamp": ts, "control": [0.6] * 8 + [0.0] * 4})
    b.text(1000, "takeoff")
    b.write(path, cut)


class PlotFlightTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def assert_png(self, path):
        with open(path, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", path)
        self.assertGreater(os.path.getsize(path), 5000, path)

    def test_reader_flattens_nested_arrays_and_drops_padding(self):
        path = os.path.join(self.dir, "f.ulg")
        flight_log(path)
        log = ULog(path)
        self.assertFalse(log.truncated)
        ft = log.dataset("ft_sensor_wrench")
        self.assertEqual(len(ft), 200)
        self.assertIn("w.force[2]", ft.data)
        self.assertAlmostEqual(float(ft.data["w.torque[0]"][3]), 0.5)
        self.assertAlmostEqual(float(np.max(ft.data["force_setpoint[2]"])), 10.0)
        pos = log.dataset("vehicle_local_position")
        self.assertNotIn("_padding0[0]", pos.data)
        self.assertAlmostEqual(float(pos.data["y"][100]), 0.5 * 5.0, places=5)
        self.assertEqual(log.dataset("actuator_motors", 1).name, "actuator_motors")
        self.assertEqual(len(log.dataset("actuator_motors", 1)), 0)
        self.assertEqual(log.logged[0][2], "takeoff")

    def test_every_figure_from_a_full_log(self):
        path = os.path.join(self.dir, "flight.ulg")
        flight_log(path)
        made, skipped = plot_flight.plot(path, os.path.join(self.dir, "out"))
        self.assertEqual(skipped, {})
        names = sorted(os.path.basename(p) for p in made)
        self.assertEqual(names, ["arm_joints.png", "force.png", "force_windows.png", "position.png",
                                 "thickness.png", "tilt_thrust.png"])
        for p in made:
            self.assert_png(p)

    def test_measurement_windows_found(self):
        t = np.arange(0, 10, 0.05)
        active = ((t > 2) & (t < 4)) | ((t > 6) & (t < 8))
        spans = plot_flight.windows(t, active)
        self.assertEqual(len(spans), 2)
        self.assertAlmostEqual(spans[0][0], 2.05, places=6)
        self.assertAlmostEqual(spans[1][1], 7.95, places=6)

    def test_bare_log_skips_every_figure_without_crashing(self):
        path = os.path.join(self.dir, "bare.ulg")
        bare_log(path)
        made, skipped = plot_flight.plot(path, os.path.join(self.dir, "out"))
        self.assertEqual(made, [])
        self.assertEqual(set(skipped), {"position", "arm_joints", "thickness", "force", "tilt_thrust"})
        self.assertIn("vehicle_local_position", skipped["position"])
        self.assertEqual(plot_flight.main([path, "-o", os.path.join(self.dir, "out2")]), 0)

    def test_truncated_log_still_plots(self):
        path = os.path.join(self.dir, "cut.ulg")
        flight_log(path, cut=7)
        log = ULog(path)
        self.assertTrue(log.truncated)
        made, _ = plot_flight.plot(path, os.path.join(self.dir, "out"))
        self.assertIn("position.png", [os.path.basename(p) for p in made])

    @unittest.skipUnless(os.environ.get("OMNINDT_ULOG_BIN"), "OMNINDT_ULOG_BIN not set (CTest sets it)")
    def test_cpp_reader_agrees_with_this_reader(self):
        """omnindt-ulog csv and this module decode the same file to the same numbers."""
        path = os.path.join(self.dir, "x.ulg")
        flight_log(path)
        log = ULog(path)
        for topic in ("ft_sensor_wrench", "tilt_allocator_status", "vehicle_local_position"):
            out = subprocess.run([os.environ["OMNINDT_ULOG_BIN"], "csv", path, topic], check=True,
                                 capture_output=True, text=True).stdout
            rows = list(csv.DictReader(io.StringIO(out)))
            ds = log.dataset(topic)
            self.assertEqual(len(rows), len(ds), topic)
            self.assertEqual(set(rows[0].keys()), set(ds.data.keys()), topic)
            for name, col in ds.data.items():
                # Text of a float32 (%.9g) parses back to the same float32, not to its double.
                cpp = np.array([float(r[name]) for r in rows]).astype(col.dtype)
                np.testing.assert_array_equal(cpp, col, err_msg=f"{topic}.{name}")

    def test_not_a_ulog_fails_cleanly(self):
        path = os.path.join(self.dir, "x.ulg")
        with open(path, "wb") as f:
            f.write(b"hello world, not a log")
        self.assertEqual(plot_flight.main([path]), 1)


if __name__ == "__main__":
    unittest.main()
