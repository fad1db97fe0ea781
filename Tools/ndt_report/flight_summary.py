#!/usr/bin/env python3
"""The measurements of an NDT flight, recomputed from its ULog (and the inspection report).

    flight_summary.py <log.ulg> [--report <workdir>/inspection/report.jsonl]

One row per measurement cycle, read from the flight log as any ULog reader can: the thickness
from thickness_measurement; the contact phase (CONTACT start to the end of MEASURE) and the
measurement window from ndt_mission_status and thickness_measurement; the contact force from the
simulator's truth (sim_arm_body_load.contact_normal_force) when the log has it, else the arm's
measured force (arm_status.contact_force); the base from ground truth, else the estimate.
  force mean, RMSE vs F_D   over the measurement window
  overshoot                 peak force over F_D from the contact request to the end of MEASURE
  settling                  last time the force (0.1 s mean) leaves F_D +- 2 % in that span, after the request
  base drift                largest distance of the base from where it was at the contact request
  duration                  from the cycle's start to its record
Needs numpy (Tools/setup.sh installs it) and Tools/plot_flight/ulog.py.
"""

import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plot_flight"))
import ulog  # noqa: E402

PHASE_CONTACT, PHASE_MEASURE, PHASE_RETRACT = 5, 6, 7
REASONS = {0: "none", 1: "contact lost", 2: "force limit", 3: "F/T stale", 4: "F/T saturated", 5: "no reading",
           6: "RC loss", 7: "vision loss", 8: "base drift", 9: "low battery", 10: "pilot abort",
           11: "command abort", 12: "arm fault", 13: "tare failed", 14: "pump failed", 15: "not flying",
           16: "no contact"}


def series(ds, field):
    return ds.data["timestamp"].astype(np.float64) * 1e-6, ds.data[field].astype(np.float64)


def window(t, v, t0, t1):
    m = (t >= t0) & (t < t1)
    return t[m], v[m]


def measurement_rows(log):
    status = log.dataset("ndt_mission_status")
    records = log.dataset("thickness_measurement")
    if status is None or records is None:
        return [], "no ndt_mission_status / thickness_measurement in the log"
    truth = log.dataset("sim_arm_body_load")
    if truth is not None:
        ft, fv = series(truth, "contact_normal_force")
        source = "contact truth"
    else:
        ft, fv = series(log.dataset("arm_status"), "contact_force")
        source = "measured (arm_status)"
    base = log.dataset("vehicle_ground_truth_odometry") or log.dataset("vehicle_odometry")
    bt = base.data["timestamp"].astype(np.float64) * 1e-6
    bp = base.array("position")
    st, phase = series(status, "phase")
    rows = []
    for i in range(len(records)):
        r = {k: records.data[k][i] for k in records.data}
        t_start = r["timestamp_start"] * 1e-6
        t_end = r["timestamp_end"] * 1e-6
        fd = float(r["force_setpoint"])
        # The contact request: the last switch to CONTACT before the measurement window.
        before = np.where((st <= t_start) & (phase == PHASE_CONTACT))[0]
        t_req = st[before[0]] if len(before) else float("nan")
        if len(before):
            first = before[-1]
            while first > 0 and phase[first - 1] == PHASE_CONTACT:
                first -= 1
            t_req = st[first]
        row = {"point": int(r["point_id"]), "cycle": int(r["cycle"]),
               "status": "ok" if r["status"] == 0 else "failed (%s)" % REASONS.get(int(r["reason"]), r["reason"]),
               "thickness": float(r["thickness_mean"]), "n": int(r["sample_count"]), "fd": fd}
        wt, wv = window(ft, fv, t_start, t_end)
        row["force_mean"] = float(np.mean(wv)) if len(wv) else float("nan")
        row["force_rmse"] = float(math.sqrt(np.mean((wv - fd) ** 2))) if len(wv) else float("nan")
        ct, cv = window(ft, fv, t_req, t_end)
        row["overshoot"] = max(0.0, float(np.max(cv)) - fd) / fd if len(cv) and fd > 0 else float("nan")
        settle = float("nan")
        if len(cv) > 1:
            dt = float(np.median(np.diff(ct)))
            k = max(1, int(round(0.05 / dt)))
            kernel = np.ones(2 * k + 1) / (2 * k + 1)
            smooth = np.convolve(cv, kernel, mode="same")[k:-k] if len(cv) > 2 * k else cv
            ts = ct[k:-k] if len(cv) > 2 * k else ct
            outside = np.where(np.abs(smooth - fd) > 0.02 * fd)[0]
            settle = float(ts[outside[-1]] - t_req) if len(outside) else 0.0
        row["settling"] = settle
        m = (bt >= t_req) & (bt < t_end)
        row["drift"] = float(np.max(np.linalg.norm(bp[m] - bp[m][0], axis=1))) if np.any(m) else float("nan")
        cycle_start = np.where((st <= t_req) & (phase == 0))[0]
        row["duration"] = r["timestamp"] * 1e-6 - (st[cycle_start[-1]] if len(cycle_start) else t_req)
        rows.append(row)
    return rows, source


def fmt(v, spec):
    return format(v, spec) if isinstance(v, (int, float)) and math.isfinite(v) else "-"


def print_table(rows, source, out):
    out.write("measurement figures from the flight log (force: %s)\n" % source)
    head = ("point", "cycle", "status", "thickness mm", "n", "F mean N", "F RMSE N", "overshoot %",
            "settling s", "base drift mm", "duration s")
    widths = (5, 5, 18, 12, 3, 8, 8, 11, 10, 13, 10)
    out.write("  ".join(h.rjust(w) for h, w in zip(head, widths)) + "\n")
    for r in rows:
        cells = (str(r["point"]), str(r["cycle"]), r["status"], fmt(r["thickness"], ".3f"), str(r["n"]),
                 fmt(r["force_mean"], ".3f"), fmt(r["force_rmse"], ".4f"), fmt(100 * r["overshoot"], ".1f"),
                 fmt(r["settling"], ".2f"), fmt(1e3 * r["drift"], ".1f"), fmt(r["duration"], ".1f"))
        out.write("  ".join(c.rjust(w) for c, w in zip(cells, widths)) + "\n")


def main(argv=None, out=sys.stdout):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("log", help="the flight's ULog")
    p.add_argument("--report", help="the inspection report (JSON Lines), to name it")
    a = p.parse_args(argv)
    log = ulog.ULog(a.log)
    rows, source = measurement_rows(log)
    if not rows:
        out.write("no measurement in %s (%s)\n" % (a.log, source))
        return 1
    print_table(rows, source, out)
    out.write("log:    %s\n" % os.path.abspath(a.log))
    if a.report:
        out.write("report: %s\n" % os.path.abspath(a.report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
