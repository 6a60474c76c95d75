#!/usr/bin/python3
"""Plots of the wave runs behind docs/waves.md, from their output folders.

Usage:
  tools/plot_waves.py flume --height H --out PNG RUN [RUN ...]
      the surface at the H_mid_m gauge (eta_mid_m) against time, and the height at the gauges
      H_1L_m, H_2L_m, H_mid_m, H_3L_m (1, 2, 2.5, 3 wavelengths out) over the target H, one
      line per run (labelled by its spacing), with the +-5 % band;
  tools/plot_waves.py floe --height H --kh KH --out PNG RUN [RUN ...]
      each run's first floe: heave z - z0 and surge x - x0 against time, with the orbit's
      amplitudes H/2 and (H/2)/tanh(kh) of a small floe;
  tools/plot_waves.py sweep --height H --kh KH --wavelength L --out PNG RUN [RUN ...]
      heave_amp_m / (H/2) and surge_amp_m / ((H/2)/tanh kh) against lambda / L, the floe's
      length L taken from the folder's name, which ends in L<length in m> (runs/sweep/L0.39).
Prints the numbers it plots.
"""
import argparse
import csv
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    if not os.path.exists(path):
        sys.exit(f"{path}: no such file")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{path}: no rows")
    return rows


def last_observables(run):
    return read_csv(os.path.join(run, "observables.csv"))[-1]


def spacing_of(run):
    path = os.path.join(run, "summary.json")
    if os.path.exists(path):
        with open(path) as f:
            return json.load(f).get("spacing_m")
    return None


def label_of(run):
    l0 = spacing_of(run)
    return f"{os.path.basename(os.path.normpath(run))} (l0 = {l0 * 1000:g} mm)" if l0 else os.path.basename(run)


def plot_flume(args):
    fig, ax = plt.subplots(2, 1, figsize=(8, 8))
    gauges = [("H_1L_m", 1.0), ("H_2L_m", 2.0), ("H_mid_m", 2.5), ("H_3L_m", 3.0)]
    for run in args.runs:
        rows = read_csv(os.path.join(run, "observables.csv"))
        if "eta_mid_m" in rows[0]:
            t = [float(r["t"]) for r in rows]
            eta = [float(r["eta_mid_m"]) for r in rows]
            mean = sum(eta) / len(eta)
            ax[0].plot(t, [e - mean for e in eta], lw=0.8, label=label_of(run))
        last = rows[-1]
        xs, hs = [], []
        for key, multiple in gauges:
            if key in last and float(last[key]) > 0.0:
                xs.append(multiple), hs.append(float(last[key]) / args.height)
        ax[1].plot(xs, hs, "o-", label=label_of(run))
        print(label_of(run), " ".join(f"{m:g}L: {h:.4f}" for m, h in zip(xs, hs)))
    ax[0].axhline(0.5 * args.height, color="k", ls=":", lw=0.8)
    ax[0].axhline(-0.5 * args.height, color="k", ls=":", lw=0.8, label="+-H/2 (target)")
    ax[0].set_xlabel("t [s]")
    ax[0].set_ylabel("eta - mean at 2.5 lambda [m]")
    ax[0].legend(fontsize=7)
    ax[1].axhspan(0.95, 1.05, color="0.9", label="+-5 %")
    ax[1].axhline(1.0, color="k", lw=0.8)
    ax[1].set_xlabel("distance from the paddle [wavelengths]")
    ax[1].set_ylabel("H / H_target (zero up-crossing)")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)


def first_floe(run):
    rows = read_csv(os.path.join(run, "bodies.csv"))
    label = rows[0]["label"]
    return label, [r for r in rows if r["label"] == label]


def plot_floe(args):
    heave_ref, surge_ref = 0.5 * args.height, 0.5 * args.height / math.tanh(args.kh)
    fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for run in args.runs:
        label, rows = first_floe(run)
        t = [float(r["t"]) for r in rows]
        x0, z0 = float(rows[0]["x"]), float(rows[0]["z"])
        ax[0].plot(t, [float(r["z"]) - z0 for r in rows], lw=0.8, label=f"{label}: {label_of(run)}")
        ax[1].plot(t, [float(r["x"]) - x0 for r in rows], lw=0.8, label=f"{label}: {label_of(run)}")
        last = last_observables(run)
        print(label_of(run), label, {k: float(v) for k, v in last.items() if k.endswith(("_amp_m", "_m_s", "_rad"))})
    for a, ref, name in ((ax[0], heave_ref, "H/2"), (ax[1], surge_ref, "(H/2)/tanh kh")):
        a.axhline(ref, color="k", ls=":", lw=0.8, label=f"+-{name} (small floe)")
        a.axhline(-ref, color="k", ls=":", lw=0.8)
        a.legend(fontsize=7)
    ax[0].set_ylabel("heave z - z0 [m]")
    ax[1].set_ylabel("surge x - x0 [m]")
    ax[1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)


def crossing_half_height(t, v, t_start):
    """Half the mean zero-up-crossing height of v(t) about its mean over t >= t_start (the
    measure wave_height uses for the surface), for comparing a floe's heave with H/2."""
    pairs = [(a, b) for a, b in zip(t, v) if a >= t_start]
    mean = sum(b for _, b in pairs) / len(pairs)
    heights, hi, lo, started = [], -1e300, 1e300, False
    for (_, a), (_, b) in zip(pairs, pairs[1:]):
        if a - mean < 0.0 <= b - mean:
            if started:
                heights.append(hi - lo)
            started, hi, lo = True, -1e300, 1e300
        hi, lo = max(hi, b), min(lo, b)
    return 0.5 * sum(heights) / len(heights) if heights else float("nan")


def plot_sweep(args):
    heave_ref, surge_ref = 0.5 * args.height, 0.5 * args.height / math.tanh(args.kh)
    points = []
    for run in args.runs:
        m = re.search(r"L([0-9.]+)/?$", run)
        if not m:
            sys.exit(f"{run}: the folder's name must end in L<floe length in m>")
        length = float(m.group(1))
        last = last_observables(run)
        _, rows = first_floe(run)
        heave_crossing = crossing_half_height([float(r["t"]) for r in rows], [float(r["z"]) for r in rows], args.t_start)
        points.append((args.wavelength / length, float(last["heave_amp_m"]) / heave_ref,
                       float(last["surge_amp_m"]) / surge_ref, float(last.get("pitch_amp_rad", "nan")),
                       float(last.get("drift_m_s", "nan")), heave_crossing / heave_ref,
                       float(last.get("H_mid_m", "nan"))))
    points.sort()
    print("lambda/L  heave/(H/2)  surge/((H/2)/tanh kh)  pitch [rad]  drift [m/s]  "
          "heave crossing half-height/(H/2)  H_mid_m")
    for p in points:
        print(f"{p[0]:7.2f}  {p[1]:10.3f}  {p[2]:10.3f}  {p[3]:10.4f}  {p[4]:+.4f}  {p[5]:10.3f}  {p[6]:.4f}")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot([p[0] for p in points], [p[1] for p in points], "o-", label="heave / (H/2)")
    ax.plot([p[0] for p in points], [p[2] for p in points], "s-", label="surge / ((H/2)/tanh kh)")
    ax.plot([p[0] for p in points], [p[5] for p in points], "^--", label="heave's crossing half-height / (H/2)")
    # A floe that rides the wave averaged over its length (the Froude-Krylov long-body limit,
    # no diffraction): |sin(kL/2) / (kL/2)|, kL/2 = pi L / lambda.
    ratios = [1.0 + 0.05 * i for i in range(300)]
    ax.plot(ratios, [abs(math.sin(math.pi / r) / (math.pi / r)) for r in ratios], color="0.5", lw=0.8,
            label="|sin(kL/2) / (kL/2)|: the wave averaged over the floe")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axvline(2.0, color="0.6", ls="--", lw=0.8, label="lambda = 2 L")
    ax.set_xscale("log")
    ax.set_xlabel("lambda / L")
    ax.set_ylabel("amplitude over the small-floe limit")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("kind", choices=["flume", "floe", "sweep"])
    p.add_argument("runs", nargs="+")
    p.add_argument("--height", type=float, required=True, help="target wave height H [m]")
    p.add_argument("--kh", type=float, default=1.2)
    p.add_argument("--wavelength", type=float, default=0.0, help="lambda [m]")
    p.add_argument("--t-start", type=float, default=11.6, help="start of the window (sweep) [s]")
    p.add_argument("--out", required=True, help="PNG file to write")
    args = p.parse_args()
    if args.kind == "sweep" and not args.wavelength > 0.0:
        sys.exit("sweep needs --wavelength")
    {"flume": plot_flume, "floe": plot_floe, "sweep": plot_sweep}[args.kind](args)


if __name__ == "__main__":
    main()
