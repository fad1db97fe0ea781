#!/usr/bin/env python3
"""plot_flight: the figures of an omnindt flight, as PNG files, from a ULog file.

  plot_flight.py <log.ulg> [-o <dir>]     (default dir: <log stem>_plots next to the log)

Figures (each made only when its topics are in the log, otherwise skipped with the reason):
  position.png     reference (trajectory_setpoint.position) vs actual (vehicle_local_position) per axis,
                   with vehicle_local_position_groundtruth when the simulator logged it
  arm_joints.png   arm joint positions (arm_joint_state or arm_status .position[])
  thickness.png    echometer readings over time (thickness_sample), measurement windows and means
                   (thickness_measurement)
  force.png        contact force along the approach axis (arm_status.contact_force) with its
                   reference, plus force_windows.png: a zoom on each measurement window
                   (thickness_measurement's, else where a force reference is applied)
  tilt_thrust.png  tilt angles and unit/rotor thrusts (tilt_allocator_status), motor commands
                   (actuator_motors.control)
Needs Python 3, numpy and matplotlib (Debian packages installed by Tools/setup.sh).
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ulog import ULog, ULogError  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


class Skip(Exception):
    pass


def t_of(ds):
    return ds.data["timestamp"].astype(np.float64) * 1e-6


def need(log, *names):
    """The first dataset among names that has samples, or Skip naming what is missing."""
    for n in names:
        ds = log.dataset(n)
        if ds is not None and len(ds) > 0:
            return ds
    raise Skip("no topic " + " or ".join(names) + " in the log")


def first_field(ds, candidates):
    for c in candidates:
        if ds.has(c) or ds.has(c + "[0]"):
            return c
    return None


def vector(ds, name, n=3):
    """Field `name` as (samples, n): from name[0..n-1], or from name_x/y/z style scalars."""
    arr = ds.array(name)
    if arr.shape[1] >= n:
        return arr[:, :n]
    cols = [ds.data.get(name + s) for s in ("_x", "_y", "_z")[:n]]
    if all(c is not None for c in cols):
        return np.column_stack(cols)
    return None


def save(fig, out_dir, name, made):
    path = os.path.join(out_dir, name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    made.append(path)


def fig_position(log, out_dir, made):
    pos = need(log, "vehicle_local_position")
    ref = log.dataset("trajectory_setpoint")
    truth = log.dataset("vehicle_local_position_groundtruth")  # SITL: the simulator's truth
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(10, 7))
    for i, axis in enumerate("xyz"):
        ax = axes[i]
        if pos.has(axis):
            ax.plot(t_of(pos), pos.data[axis], label=f"{axis} actual")
        if truth is not None and len(truth) and truth.has(axis):
            ax.plot(t_of(truth), truth.data[axis], ":", color="gray", label=f"{axis} ground truth")
        if ref is not None and len(ref) and ref.has(f"position[{i}]"):
            ax.plot(t_of(ref), ref.data[f"position[{i}]"], "--", label=f"{axis} reference")
        ax.set_ylabel(f"{axis} (m, NED)")
        ax.grid(True)
        ax.legend(loc="upper right")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle("Position: reference vs actual")
    save(fig, out_dir, "position.png", made)


def fig_arm(log, out_dir, made):
    ds = need(log, "arm_joint_state", "arm_status")
    q = ds.array("position")
    if q.shape[1] == 0:
        raise Skip(f"{ds.name} has no position[] field")
    fig, ax = plt.subplots(figsize=(10, 5))
    for j in range(q.shape[1]):
        ax.plot(t_of(ds), q[:, j], label=f"joint {j + 1}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("joint position (rad)")
    ax.set_title(f"Arm joint positions ({ds.name})")
    ax.grid(True)
    ax.legend(loc="upper right", ncol=min(q.shape[1], 5))
    save(fig, out_dir, "arm_joints.png", made)


def fig_thickness(log, out_dir, made):
    ds = need(log, "thickness_sample")
    valid = ds.data["valid"].astype(bool)
    t = t_of(ds)
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t[valid], ds.data["thickness"][valid], ".", label="reading (thickness_sample)")
    if np.any(~valid):
        y0 = np.nanmedian(ds.data["thickness"][valid]) if np.any(valid) else 0.0
        ax.plot(t[~valid], np.full(np.count_nonzero(~valid), y0), "x", color="0.6", label="no reading")
    rec = log.dataset("thickness_measurement")
    if rec is not None and len(rec):
        for i in range(len(rec)):
            a, b = rec.data["timestamp_start"][i] * 1e-6, rec.data["timestamp_end"][i] * 1e-6
            ok = rec.data["status"][i] == 0
            ax.axvspan(a, b, color="tab:green" if ok else "tab:red", alpha=0.15)
            if ok:
                ax.hlines(rec.data["thickness_mean"][i], a, b, colors="tab:green", label="measurement mean" if i == 0 else None)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("thickness (mm)")
    ax.set_title("Echometer: wall thickness (measurement windows shaded)")
    ax.grid(True)
    ax.legend(loc="upper right")
    save(fig, out_dir, "thickness.png", made)


def _force_signals(log):
    """(t, measured force magnitude or normal component, t_ref, reference) from what the log has."""
    for name in ("arm_status", "ft_sensor_wrench"):
        ds = log.dataset(name)
        if ds is None or not len(ds):
            continue
        meas = first_field(ds, ["contact_force", "force_measured", "force", "force_normal"])
        if meas is None:
            continue
        m = vector(ds, meas)
        measured = np.linalg.norm(m, axis=1) if m is not None else ds.data[meas].astype(np.float64)
        t_ref, ref = None, None
        for rname in (name, "arm_status", "interaction_setpoint"):
            rds = log.dataset(rname)
            if rds is None or not len(rds):
                continue
            rf = first_field(rds, ["force_setpoint", "force_reference", "force_ref", "force_desired"])
            if rf is not None:
                r = vector(rds, rf)
                ref = np.linalg.norm(r, axis=1) if r is not None else rds.data[rf].astype(np.float64)
                t_ref = t_of(rds)
                break
        return t_of(ds), measured, t_ref, ref, f"{name}.{meas}"
    raise Skip("no interaction force (ft_sensor_wrench or arm_status force fields) in the log")


def windows(t, active, min_gap=1.0):
    """Contiguous [start, end] spans where active, merged across gaps shorter than min_gap."""
    spans = []
    idx = np.flatnonzero(active)
    if idx.size == 0:
        return spans
    start = prev = t[idx[0]]
    for k in idx[1:]:
        if t[k] - prev > min_gap:
            spans.append((start, prev))
            start = t[k]
        prev = t[k]
    spans.append((start, prev))
    return spans


def fig_force(log, out_dir, made):
    t, f, t_ref, ref, label = _force_signals(log)
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t, f, label=f"measured ({label})")
    if ref is not None:
        ax.plot(t_ref, ref, "--", label="reference")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax.set_title("Interaction force")
    ax.grid(True)
    ax.legend(loc="upper right")
    save(fig, out_dir, "force.png", made)
    # Measurement windows: the thickness measurements' own windows when logged, else where a
    # reference is applied, else where contact force is felt.
    rec = log.dataset("thickness_measurement")
    if rec is not None and len(rec):
        spans = [(rec.data["timestamp_start"][i] * 1e-6, rec.data["timestamp_end"][i] * 1e-6) for i in range(len(rec))]
    elif ref is not None:
        spans = windows(t_ref, ref > 0.1)
    else:
        spans = windows(t, f > max(0.5, 0.1 * float(np.nanmax(f)) if f.size else 0.5))
    if not spans:
        print("plot_flight: skipped force_windows.png: no measurement window (no force reference or contact)")
        return
    spans = spans[:8]
    fig, axes = plt.subplots(len(spans), 1, figsize=(10, 2.6 * len(spans)), squeeze=False)
    for ax, (a, b) in zip(axes[:, 0], spans):
        margin = max(0.5, 0.1 * (b - a))
        sel = (t >= a - margin) & (t <= b + margin)
        ax.plot(t[sel], f[sel], label="measured")
        if ref is not None:
            rs = (t_ref >= a - margin) & (t_ref <= b + margin)
            ax.plot(t_ref[rs], ref[rs], "--", label="reference")
        ax.set_title(f"window {a:.1f} s to {b:.1f} s")
        ax.set_ylabel("force (N)")
        ax.grid(True)
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].legend(loc="upper right")
    save(fig, out_dir, "force_windows.png", made)


def fig_tilt_thrust(log, out_dir, made):
    st = log.dataset("tilt_allocator_status")
    mot = log.dataset("actuator_motors")
    if (st is None or not len(st)) and (mot is None or not len(mot)):
        raise Skip("no topic tilt_allocator_status or actuator_motors in the log")
    rows = []
    if st is not None and len(st):
        n_units = int(np.max(st.data["unit_count"])) if st.has("unit_count") else st.array("unit_angle").shape[1]
        n_units = n_units or st.array("unit_angle").shape[1]
        rows.append(("tilt angle (deg)", t_of(st), np.degrees(st.array("unit_angle")[:, :n_units]), "unit"))
        thrust = st.array("rotor_thrust")
        if thrust.shape[1] and np.any(thrust):
            rows.append(("rotor thrust (N)", t_of(st), thrust[:, :2 * n_units], "rotor"))
        else:
            rows.append(("unit thrust (N)", t_of(st), st.array("unit_thrust")[:, :n_units], "unit"))
    if mot is not None and len(mot):
        c = mot.array("control")
        used = [i for i in range(c.shape[1]) if np.any(np.isfinite(c[:, i]) & (c[:, i] != 0))]
        rows.append(("motor command [0, 1]", t_of(mot), c[:, used] if used else c[:, :8], "motor"))
    fig, axes = plt.subplots(len(rows), 1, sharex=True, figsize=(10, 3 * len(rows)), squeeze=False)
    for ax, (ylabel, t, y, what) in zip(axes[:, 0], rows):
        for j in range(y.shape[1]):
            ax.plot(t, y[:, j], label=f"{what} {j + 1}")
        ax.set_ylabel(ylabel)
        ax.grid(True)
        if y.shape[1]:
            ax.legend(loc="upper right", ncol=4, fontsize="small")
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle("Tilt angles and rotor thrusts")
    save(fig, out_dir, "tilt_thrust.png", made)


FIGURES = [
    ("position", fig_position),
    ("arm_joints", fig_arm),
    ("thickness", fig_thickness),
    ("force", fig_force),
    ("tilt_thrust", fig_tilt_thrust),
]


def plot(path, out_dir):
    """Writes every figure the log supports; returns (written paths, {figure: skip reason})."""
    log = ULog(path)
    os.makedirs(out_dir, exist_ok=True)
    made, skipped = [], {}
    for name, fn in FIGURES:
        try:
            fn(log, out_dir, made)
        except Skip as e:
            skipped[name] = str(e)
            print(f"plot_flight: skipped {name}.png: {e}")
    if log.truncated:
        print("plot_flight: note: the log ends with an incomplete message (ignored)")
    for p in made:
        print(f"plot_flight: wrote {p}")
    return made, skipped


def main(argv=None):
    ap = argparse.ArgumentParser(description="PNG figures of an omnindt flight from a ULog file")
    ap.add_argument("log", help="ULog file (.ulg)")
    ap.add_argument("-o", "--out", help="output directory (default: <log stem>_plots)")
    args = ap.parse_args(argv)
    out = args.out or os.path.splitext(args.log)[0] + "_plots"
    try:
        plot(args.log, out)
    except (OSError, ULogError) as e:
        print(f"plot_flight: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
