#!/usr/bin/env python3
"""Early dam-break front against its references, without and with a time shift.

Usage: tools/front_lag.py RUN_DIR [RUN_DIR ...]  (runs of scenes/martin_moyce_n2_2d.toml or
martin_moyce_n1_2d.toml; the column width a and n^2 are read from the scene's name)

For each run: Z = x/a of the `front_x_m` observable against T = n t sqrt(g/a), compared with
Martin & Moyce (1952, Table 2 for n^2 = 2; the square column for n^2 = 1) and, for n^2 = 2, with
Koshizuka & Oka's experiment and their MPS result (1996; same L x 2L column, same Z and T).
Prints, per reference: the largest |dZ| over the reference points with 0.5 <= T <= 3 with no
shift, the best constant shift dT over [-1, 1] (dT > 0: the run is ahead of the reference by dT)
and its |dZ|, and the shift that matches the reference at each of its points (where the run's
front is at the reference Z), which says whether the offset is a start-up lag (constant) or a
speed difference (growing with T).
"""
import csv
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.join(HERE, "..", "..", "shared", "validation")
DATA = os.path.join(HERE, "..", "tests", "data")


def table(path, zcol, tcol):
    rows = [r for r in csv.DictReader(l for l in open(path) if not l.startswith("#"))]
    return [(float(r[tcol]), float(r[zcol])) for r in rows if r[tcol] and r[zcol]]


def references(n2):
    def find(name):
        for d in (DATA, SHARED):
            if os.path.exists(os.path.join(d, name)):
                return os.path.join(d, name)
        return None
    refs = []
    if n2 == 2:
        refs.append(("Martin & Moyce n2=2", table(find("martin_moyce_1952_n2-2_a2.25in_surge_front_table.csv"),
                                                  "Z_x_over_a", "T_table_t_sqrt_2g_over_a")))
        for name, label in (("koshizuka_oka_1996_surge_front_experiment_digitized.csv", "Koshizuka & Oka experiment"),
                            ("koshizuka_oka_1996_surge_front_MPS_digitized.csv", "Koshizuka & Oka MPS")):
            p = find(name)
            if p:
                refs.append((label, table(p, "Z_x_over_L", "T_t_sqrt_2g_over_L")))
    else:
        refs.append(("Martin & Moyce n2=1", table(find("martin_moyce_1952_n2-1_a2.25in_surge_front.csv"),
                                                  "Z_x_over_a", "T_t_sqrt_g_over_a")))
    return refs


def interp(x, xs, ys):
    if x <= xs[0]:
        return ys[0]
    for i in range(1, len(xs)):
        if x <= xs[i]:
            return ys[i - 1] + (x - xs[i - 1]) / (xs[i] - xs[i - 1]) * (ys[i] - ys[i - 1])
    return ys[-1]


def run_series(run, n2, a=0.05715, g=9.81):
    rows = [r for r in csv.DictReader(l for l in open(os.path.join(run, "observables.csv")) if not l.startswith("#"))]
    n = math.sqrt(n2)
    T = [0.0] + [n * float(r["t"]) * math.sqrt(g / a) for r in rows]
    Z = [1.0] + [float(r["front_x_m"]) / a for r in rows]
    return T, Z


def worst(T, Z, ref, shift):
    pts = [(t, z) for t, z in ref if 0.5 <= t <= 3.0]
    return max(abs(interp(t - shift, T, Z) - z) for t, z in pts)


def main():
    for run in sys.argv[1:]:
        scene = open(os.path.join(run, "summary.json")).read()
        n2 = 1 if "martin_moyce_n1" in scene else 2
        T, Z = run_series(run, n2)
        print(f"{run} (n^2 = {n2})")
        for label, ref in references(n2):
            zero = worst(T, Z, ref, 0.0)
            best = min((worst(T, Z, ref, k / 100.0), k / 100.0) for k in range(-100, 101))
            # The shift at each reference point: the time the run reaches the reference's Z.
            local = []
            for t, z in ref:
                if not (0.5 <= t <= 3.0) or z <= Z[0] or z >= max(Z):
                    continue
                i = next(i for i in range(1, len(Z)) if Z[i] >= z)
                tr = T[i - 1] + (z - Z[i - 1]) / (Z[i] - Z[i - 1]) * (T[i] - T[i - 1])
                local.append((t, t - tr))
            lag = ", ".join(f"T={t:.2f}: {s:+.2f}" for t, s in local)
            print(f"  {label:28s} no shift |dZ| {zero:.3f}; best dT {best[1]:+.2f} -> |dZ| {best[0]:.3f}; shift per point: {lag}")


if __name__ == "__main__":
    main()
