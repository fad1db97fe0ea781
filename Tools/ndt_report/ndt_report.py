#!/usr/bin/env python3
"""Inspection report (JSON Lines, one measurement record a line) -> CSV and a summary table.

    ndt_report.py <workdir>/inspection/report.jsonl            # summary table on stdout
    ndt_report.py report.jsonl --csv report.csv                # also the CSV (--csv - : stdout)

The records are written by ndt_mission (lib/inspection/ReportWriter); their keys are documented
in lib/inspection/README.md. A trailing partial line (what a killed writer leaves) is ignored
with a note; a complete line that is not a record is reported with its line number and makes the
exit status 1. Python standard library only.
"""

import argparse
import csv
import json
import math
import sys

ARRAYS = {"ee_position_ned_m": 3, "ee_q_ned": 4, "base_position_ned_m": 3, "base_q_ned": 4}
CSV_COLUMNS = [
    "point_id", "cycle", "status", "reason", "source", "thickness_mean_mm", "thickness_std_mm",
    "thickness_min_mm", "thickness_max_mm", "sample_count", "no_reading_count", "echo_count",
    "velocity_m_s", "force_setpoint_n", "force_mean_n", "force_std_n", "force_rmse_n",
    "alignment_error_deg", "base_drift_max_m", "reseats", "duration_s", "utc", "timestamp_us",
    "cycle_start_us", "window_start_us", "window_end_us",
] + [f"{name}[{i}]" for name, n in ARRAYS.items() for i in range(n)]
REQUIRED = ("point_id", "cycle", "status")


def read_records(path, warn):
    """Returns (records, problems): the complete, valid lines as dicts, and the count of bad lines."""
    with open(path, "rb") as f:
        data = f.read()
    lines = data.split(b"\n")
    tail = lines.pop()  # after the last '\n': empty, or a torn record
    if tail:
        warn(f"{path}: ignoring a partial last line ({len(tail)} bytes, a record cut by a kill)")
    records, problems = [], 0
    for number, raw in enumerate(lines, start=1):
        if not raw.strip():
            continue
        try:
            record = json.loads(raw.decode("utf-8"))
            if not isinstance(record, dict) or any(k not in record for k in REQUIRED):
                raise ValueError("not a measurement record")
            if record["status"] not in ("ok", "failed"):
                raise ValueError(f"status {record['status']!r}")
            if record["status"] == "failed" and record.get("thickness_mean_mm") is not None:
                raise ValueError("a failed record carries a thickness")
        except (ValueError, UnicodeDecodeError) as e:
            warn(f"{path}:{number}: {e}")
            problems += 1
            continue
        records.append(record)
    return records, problems


def number(value):
    return value if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) else None


def force_rmse(record):
    """RMS of (force - F_D) over the window: the record's value, or from mean and std (population)."""
    rmse = number(record.get("force_rmse_n"))
    if rmse is not None:
        return rmse
    mean, std, fd = (number(record.get(k)) for k in ("force_mean_n", "force_std_n", "force_setpoint_n"))
    if mean is None or std is None or fd is None:
        return None
    return math.sqrt(std * std + (mean - fd) ** 2)


def csv_row(record):
    row = {}
    for column in CSV_COLUMNS:
        if "[" in column:
            name, index = column[:-1].split("[")
            values = record.get(name) or []
            value = values[int(index)] if int(index) < len(values) else None
        elif column == "force_rmse_n":
            value = force_rmse(record)
        else:
            value = record.get(column)
        row[column] = "" if value is None else value
    return row


def write_csv(records, out):
    writer = csv.DictWriter(out, fieldnames=CSV_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for record in records:
        writer.writerow(csv_row(record))


def fmt(value, spec, missing="-"):
    value = number(value)
    return missing if value is None else format(value, spec)


def summary(records):
    """The readable table: one line per measurement, then totals."""
    header = ("point", "cycle", "result", "thickness mm", "n", "force N", "RMSE N", "align deg", "drift m", "time s")
    rows = []
    for r in records:
        result = "ok" if r["status"] == "ok" else f"failed: {r.get('reason', '?')}"
        if r.get("reseats"):
            result += f" ({r['reseats']} re-seat{'s' if r['reseats'] > 1 else ''})"
        thickness = "-"
        if r["status"] == "ok" and number(r.get("thickness_mean_mm")) is not None:
            thickness = f"{r['thickness_mean_mm']:.2f} ± {fmt(r.get('thickness_std_mm'), '.3f', '?')}"
        rows.append((str(r["point_id"]), str(r["cycle"]), result, thickness, str(r.get("sample_count", "-")),
                     fmt(r.get("force_mean_n"), ".2f"), fmt(force_rmse(r), ".3f"),
                     fmt(r.get("alignment_error_deg"), ".1f"), fmt(r.get("base_drift_max_m"), ".3f"),
                     fmt(r.get("duration_s"), ".1f")))
    widths = [max(len(h), *(len(row[i]) for row in rows)) if rows else len(h) for i, h in enumerate(header)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip(), "  ".join("-" * w for w in widths)]
    lines += ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in rows]
    ok = [r for r in records if r["status"] == "ok"]
    lines.append("")
    lines.append(f"{len(records)} measurements: {len(ok)} ok, {len(records) - len(ok)} failed")
    points = {}
    for r in ok:
        points.setdefault(r["point_id"], []).append(r["thickness_mean_mm"])
    for point, values in sorted(points.items()):
        mean = sum(values) / len(values)
        spread = max(values) - min(values)
        lines.append(f"  point {point}: {mean:.2f} mm over {len(values)} cycle(s), spread {spread:.3f} mm")
    return "\n".join(lines) + "\n"


def main(argv=None, out=sys.stdout, err=sys.stderr):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report", help="inspection report (JSON Lines)")
    parser.add_argument("--csv", metavar="FILE", help="write the records as CSV ('-' for stdout)")
    parser.add_argument("--quiet", action="store_true", help="no summary table")
    args = parser.parse_args(argv)
    try:
        records, problems = read_records(args.report, lambda text: print(text, file=err))
    except OSError as e:
        print(f"ndt_report: {e}", file=err)
        return 2
    if args.csv == "-":
        write_csv(records, out)
    elif args.csv:
        with open(args.csv, "w", newline="") as f:
            write_csv(records, f)
    if not args.quiet and args.csv != "-":
        out.write(summary(records))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
