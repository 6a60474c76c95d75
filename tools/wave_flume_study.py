#!/usr/bin/env python3
"""Runs scenes/wave_flume_2d.toml at a given kh, wave height and spacing, with the flume scaled to
the wavelength (gauges at 1, 2, 2.5 and 3 wavelengths from the paddle, the reflection gauges at
2.25 and 2.5, the damping zone from 3.5 to 5 wavelengths, or as --zone-start and --zone-length say), and prints one row of docs/waves.md's
table: the measured height, period and reflection against the target, and the run's wall time.

  tools/wave_flume_study.py --kh 1.2 --height 0.05 --spacing 0.005 --out runs/flume_kh1.2_5mm

Linear theory as in systems/waves/wave_theory.cpp; the run itself is floe's."""
import argparse, json, math, os, subprocess, sys, time

G = 9.81


def period_for(kh, h):
    k = kh / h
    return 2 * math.pi / math.sqrt(G * k * math.tanh(kh))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--kh", type=float, required=True)
    p.add_argument("--height", type=float, required=True, help="target H [m]")
    p.add_argument("--spacing", type=float, required=True, help="l0 [m]")
    p.add_argument("--depth", type=float, default=0.3, help="still water depth h [m]")
    p.add_argument("--floe", default=os.environ.get("FLOE", "build/floe"))
    p.add_argument("--out", required=True)
    p.add_argument("--windows", type=float, default=7.0, help="periods in the observation window")
    p.add_argument("--zone-start", type=float, default=3.5, help="damping zone's start, in wavelengths from the paddle")
    p.add_argument("--zone-length", type=float, default=1.5, help="its length, in wavelengths")
    p.add_argument("--check", action="store_true", help="only `floe check` the scaled scene")
    a = p.parse_args()
    h, T = a.depth, period_for(a.kh, a.depth)
    lam = 2 * math.pi * h / a.kh
    c = lam / T
    cg = 0.5 * c * (1 + 2 * a.kh / math.sinh(2 * a.kh))
    x0, start, ramp = 0.1, 1.0, 3.0
    at = lambda n: round(x0 + n * lam, 4)
    length = at(a.zone_start + a.zone_length)
    # The window opens once the ramp's end has passed the farthest gauge (3 lambda) and the zone's
    # start (3.5 lambda) has had time to send a reflection back to it.
    t0 = start + ramp * T + at(min(a.zone_start, 3.5)) / cg + 0.5 * lam / cg + T
    t_end = t0 + a.windows * T
    sets = {
        "spacing": a.spacing, "end_time": round(t_end, 3), "domain.max": f"[{length + 0.05}, {h + 0.25}]",
        "tank.0.max": f"[{length}, {h + 0.15}]", "fluid_block.0.max": f"[{length}, {h}]",
        "wavemaker.0.height": a.height, "wavemaker.0.period": round(T, 6),
        "damping_zone.0.x_start": at(a.zone_start), "damping_zone.0.x_end": length,
        "output.snapshots": "false",
    }
    gauges = {0: at(2.5), 1: at(2.5), 3: at(1.0), 4: at(2.0), 5: at(3.0), 6: at(2.5)}
    for i, x in gauges.items():
        sets[f"observable.{i}.x"] = x
    sets["observable.2.x1"], sets["observable.2.x2"] = at(2.25), at(2.5)
    for i in range(6):
        sets[f"observable.{i}.t_start"] = round(t0, 3)
    cmd = [a.floe, "run", "scenes/wave_flume_2d.toml", "--out", a.out] if not a.check else [a.floe, "check", "scenes/wave_flume_2d.toml"]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    print(" ".join(cmd), flush=True)
    wall = time.time()
    subprocess.run(cmd, check=True)
    if a.check:
        return 0
    wall = time.time() - wall
    import csv
    rows = list(csv.DictReader(open(os.path.join(a.out, "observables.csv"))))
    last = rows[-1]
    summary = json.load(open(os.path.join(a.out, "summary.json")))
    out = {
        "kh": a.kh, "H": a.height, "T": T, "lambda": lam, "l0": a.spacing, "particles_per_H": a.height / a.spacing,
        "H_1L": float(last["H_1L_m"]), "H_2L": float(last["H_2L_m"]), "H_mid": float(last["H_mid_m"]),
        "H_3L": float(last["H_3L_m"]), "T_mid": float(last["T_mid_s"]), "Kr": float(last["Kr"]),
        "Hi": float(last["Kr_Hi_m"]), "volume_error": float(last["volume_error"]), "wall_s": wall,
        "steps": summary.get("steps"), "window": [t0, t_end],
    }
    json.dump(out, open(os.path.join(a.out, "study.json"), "w"), indent=1)
    print(json.dumps(out))


if __name__ == "__main__":
    sys.exit(main())
