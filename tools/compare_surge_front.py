#!/usr/bin/python3
"""Compares a run's surge front with Martin & Moyce (1952), as ../shared/validation/README.md says.

Usage: tools/compare_surge_front.py RUN_DIR N2 [REFERENCE_CSV]
  N2 = 1 or 2 (column aspect n^2), a = 0.05715 m.
Prints the best constant time shift dT in [-0.2, 0.2] (applied to the simulation) and the largest
|dZ| over the reference points with 0.5 <= T <= 3, then 'pass' or 'fail' for |dZ| <= 0.15.
"""
import csv
import math
import os
import sys


def read_csv(path):
    with open(path) as f:
        rows = [l for l in f if not l.startswith('#')]
    return list(csv.DictReader(rows))


def interp(x, xs, ys):
    if x <= xs[0]:
        return ys[0]
    for i in range(1, len(xs)):
        if x <= xs[i]:
            f = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
            return ys[i - 1] + f * (ys[i] - ys[i - 1])
    return ys[-1]


def compare(run_dir, n2, reference=None, a=0.05715, g=9.81):
    here = os.path.dirname(os.path.abspath(__file__))
    vdir = os.path.join(here, '..', '..', 'shared', 'validation')
    if reference is None:
        reference = os.path.join(vdir, 'martin_moyce_1952_n2-2_a2.25in_surge_front_table.csv' if n2 == 2
                                 else 'martin_moyce_1952_n2-1_a2.25in_surge_front.csv')
    ref = read_csv(reference)
    tcol = [k for k in ref[0].keys() if k.startswith('T_')][0]
    ref_T = [float(r[tcol]) for r in ref]
    ref_Z = [float(r['Z_x_over_a']) for r in ref]
    n = math.sqrt(n2)
    sim = read_csv(os.path.join(run_dir, 'observables.csv'))
    sim_T = [0.0] + [n * float(r['t']) * math.sqrt(g / a) for r in sim]
    sim_Z = [1.0] + [float(r['front_x_m']) / a for r in sim]
    best = None
    for k in range(-20, 21):
        dT = 0.01 * k
        err = max(abs(interp(T - dT, sim_T, sim_Z) - Z) for T, Z in zip(ref_T, ref_Z) if 0.5 <= T <= 3.0)
        if best is None or err < best[1]:
            best = (dT, err)
    return best


if __name__ == '__main__':
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    dT, err = compare(sys.argv[1], int(sys.argv[2]), sys.argv[3] if len(sys.argv) > 3 else None)
    print(f'shift dT = {dT:+.2f}, max |dZ| = {err:.3f} over 0.5 <= T <= 3: {"pass" if err <= 0.15 else "fail"}')
