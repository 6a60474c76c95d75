#!/usr/bin/python3
"""Report of a finished paper-case run (scenes/paper_case<N>_<d>d.toml) against the paper.

Usage: tools/paper_report.py RUN_DIR [--frames N]
Writes into RUN_DIR:
  report_trajectories.png  x(t) - x(0) and z(t) of every block over the run, the paper's stated
                           targets marked (model: a dot at its time; experiment: a bar at 1.5 s)
  report_profiles.png      the free-surface profiles profile_<t>.csv (seen from the front)
  report_frames.png        a front view (x-z) of the particles at N snapshot times (default 6;
                           needs python3-h5py and snapshots.h5; skipped otherwise)
  report.md                the observables of summary.json against the paper's numbers
The targets are the numbers the paper states in its text (SPEC.md, "The validation
experiment"); a scene that is not one of the paper's cases gets the plots without targets.
"""
import csv
import glob
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The paper's numbers per case: one table, in the Python package (floe report marks them too).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from floe_results.paper import DEPTHS, TARGETS, case_of  # noqa: E402,F401  (ensemble_report uses them from here)


def read_bodies(run):
    series = {}
    path = os.path.join(run, "bodies.csv")
    if not os.path.exists(path):
        return series
    with open(path) as f:
        for row in csv.DictReader(f):
            s = series.setdefault(row["label"], {"t": [], "x": [], "z": []})
            for k in s:
                s[k].append(float(row[k]))
    return series


def plot_trajectories(run, series, targets, title):
    fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for label, s in sorted(series.items()):
        x0 = s["x"][0]
        (line,) = ax[0].plot(s["t"], [x - x0 for x in s["x"]], label=label)
        ax[1].plot(s["t"], s["z"], color=line.get_color(), label=label)
        for name, exp, model, t_model, t_exp in targets:
            if name != f"max_dx_{label}":
                continue
            if model is not None:
                ax[0].plot([t_model or 1.5], [model], "o", color=line.get_color(), markersize=8,
                           markerfacecolor="none", label=f"{label}: paper's model {model} m")
            if exp is not None:
                ax[0].errorbar([t_exp or 1.5], [0.5 * (exp[0] + exp[1])], yerr=[[0.5 * (exp[1] - exp[0])]], fmt="s",
                               color=line.get_color(), capsize=6, label=f"{label}: experiment {exp[0]}-{exp[1]} m")
    ax[0].axvline(1.5, color="0.6", lw=0.8, ls="--")
    ax[0].set_ylabel("x(t) - x(0) [m]")
    ax[0].legend(fontsize=7, ncol=2)
    ax[0].set_title(title)
    ax[1].set_ylabel("z of the centre of mass [m]")
    ax[1].set_xlabel("t [s]")
    fig.tight_layout()
    out = os.path.join(run, "report_trajectories.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def plot_profiles(run, title):
    files = sorted(glob.glob(os.path.join(run, "profile_*.csv")))
    if not files:
        return None
    fig, ax = plt.subplots(figsize=(9, 3.8))
    for path in files:
        t = os.path.basename(path)[len("profile_"):-len(".csv")]
        xs, zs = [], []
        with open(path) as f:
            for row in csv.DictReader(f):
                xs.append(float(row["x"]))
                zs.append(float(row["z"]))
        ax.plot(xs, zs, label=f"t = {t} s")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("free surface z [m]")
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    ax.set_title(title + ": free surface seen from the front (splash excluded)", fontsize=9)
    fig.tight_layout()
    out = os.path.join(run, "report_profiles.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def plot_frames(run, count, title):
    path = os.path.join(run, "snapshots.h5")
    try:
        import h5py
    except ImportError:
        return None
    if not os.path.exists(path):
        return None
    with h5py.File(path, "r") as f:
        names = sorted(f.keys())
        if not names:
            return None
        picks = [names[round(i * (len(names) - 1) / max(count - 1, 1))] for i in range(count)]
        fig, axes = plt.subplots(count, 1, figsize=(9, 1.9 * count), sharex=True)
        axes = axes if count > 1 else [axes]
        for ax, name in zip(axes, picks):
            g = f[name]
            pos, kind = g["position"][:], g["kind"][:]
            # walls first, so the side walls of a 3D tank do not hide the water in projection
            for k, colour, size in ((1, "0.8", 0.1), (0, "tab:blue", 0.3), (4, "salmon", 0.6), (3, "tab:red", 0.6)):
                sel = kind == k
                ax.scatter(pos[sel, 0], pos[sel, 2], s=size, c=colour, linewidths=0)
            ax.set_aspect("equal")
            ax.set_ylim(-0.01, 0.3)
            ax.text(0.01, 0.8, f"t = {g.attrs['time']:.2f} s", transform=ax.transAxes, fontsize=8)
        axes[0].set_title(title + ": front view (x-z), water blue, blocks red", fontsize=9)
        axes[-1].set_xlabel("x [m]")
        fig.tight_layout()
        out = os.path.join(run, "report_frames.png")
        fig.savefig(out, dpi=110)
        plt.close(fig)
    return out


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if not args:
        sys.exit(__doc__)
    run = args[0]
    frames = 6
    if "--frames" in sys.argv:
        frames = int(sys.argv[sys.argv.index("--frames") + 1])
        args = [a for a in args if a != str(frames)]
    summary_path = os.path.join(run, "summary.json")
    if not os.path.exists(summary_path):
        sys.exit(f"{summary_path}: no such file (is {run} a finished run?)")
    with open(summary_path) as f:
        summary = json.load(f)
    known = case_of(summary.get("scene"))
    targets = TARGETS.get(known[0], []) if known else []
    title = summary.get("scene", run) + f", l0 = {summary.get('spacing_m')} m"
    series = read_bodies(run)
    written = []
    if series:
        written.append(plot_trajectories(run, series, targets, title))
    written.append(plot_profiles(run, title))
    if frames > 0:
        written.append(plot_frames(run, frames, title))
    obs = summary.get("observables", {})
    lines = [f"# {title}", "",
             f"status {summary.get('status')}, {summary.get('steps')} steps, {summary.get('simulated_time_s')} s simulated, "
             f"wall {summary.get('wall_time_s', 0):.0f} s on {summary.get('threads')} threads, "
             f"{summary.get('particles', {}).get('total')} particles", "",
             "| observable | floe | paper: experiment | paper: model |", "|---|---|---|---|"]
    by_name = {t[0]: t for t in targets}
    for name, value in obs.items():
        t = by_name.get(name)
        exp = "" if not t or not t[1] else (f"{t[1][0]}" if t[1][0] == t[1][1] else f"{t[1][0]}-{t[1][1]}") + \
            (f" (t ~ {t[4]} s)" if t and t[4] and t[4] != 1.5 else "")
        model = "" if not t or t[2] is None else f"{t[2]}" + (f" (t ~ {t[3]} s)" if t[3] else "")
        shown = "never" if value is None else (f"{value:.4f}" if isinstance(value, float) and not math.isnan(value) else str(value))
        lines.append(f"| {name} | {shown} | {exp} | {model} |")
    if known and known[2] == 2:
        lines += ["", "A 2D section: no side walls and no flow between rows; the paper's numbers are for its 3D cases."]
    report = os.path.join(run, "report.md")
    with open(report, "w") as f:
        f.write("\n".join(lines) + "\n")
    written.append(report)
    print("\n".join(lines))
    for w in written:
        if w:
            print("wrote", w)


if __name__ == "__main__":
    main()
