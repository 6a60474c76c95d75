#!/usr/bin/python3
"""Plots the floes of a finished run: x(t) and z(t) of every body's centre of mass, and the
magnitude of its contact and hydrodynamic forces, from RUN_DIR/bodies.csv.

Usage: tools/plot_bodies.py RUN_DIR [T_MAX]
Writes RUN_DIR/bodies.png and prints, per body: x and z at the start and the end, and the
largest longitudinal displacement max |x(t) - x(0)| over 0 <= t <= T_MAX (default 1.5 s, the
window of the paper's Fig. 16), in metres.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    t_max = float(sys.argv[2]) if len(sys.argv) > 2 else 1.5
    path = os.path.join(run, "bodies.csv")
    if not os.path.exists(path):
        sys.exit(f"{path}: no such file (a run with floes writes it)")
    series = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            s = series.setdefault(row["label"], {k: [] for k in ("t", "x", "z", "fc", "fh")})
            s["t"].append(float(row["t"]))
            s["x"].append(float(row["x"]))
            s["z"].append(float(row["z"]))
            s["fc"].append(math.hypot(float(row["fcx"]), float(row["fcy"]), float(row["fcz"])))
            s["fh"].append(math.hypot(float(row["fhx"]), float(row["fhy"]), float(row["fhz"])))
    if not series:
        sys.exit(f"{path}: no rows")
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    print(f"{'body':>8} {'x0 [m]':>9} {'z0 [m]':>9} {'x_end':>9} {'z_end':>9} {'max|dx| t<=' + str(t_max):>15}")
    for label, s in series.items():
        ax[0].plot(s["t"], s["x"], label=label)
        ax[1].plot(s["t"], s["z"], label=label)
        ax[2].semilogy(s["t"], [max(v, 1e-12) for v in s["fc"]], label=f"{label} contact")
        if max(s["fh"]) > 0:
            ax[2].semilogy(s["t"], [max(v, 1e-12) for v in s["fh"]], "--", label=f"{label} fluid")
        dx = max(abs(x - s["x"][0]) for t, x in zip(s["t"], s["x"]) if t <= t_max + 1e-12)
        print(f"{label:>8} {s['x'][0]:9.4f} {s['z'][0]:9.4f} {s['x'][-1]:9.4f} {s['z'][-1]:9.4f} {dx:15.4f}")
    ax[0].set_ylabel("x of CM [m]")
    ax[1].set_ylabel("z of CM [m]")
    ax[2].set_ylabel("|force| [N]")
    ax[2].set_xlabel("t [s]")
    if len(series) <= 12:
        ax[0].legend(fontsize=8)
    ax[0].set_title(os.path.basename(os.path.normpath(run)))
    fig.tight_layout()
    out = os.path.join(run, "bodies.png")
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
