#!/usr/bin/python3
"""Runs the stability suite (scenes/stability/suite.toml) and writes docs/stability.md.

Usage: tools/stability.py [SUITE] [--all] [--only NAME[,NAME...]] [--out DIR] [--doc FILE] [--report]
  --all    also the cases marked expensive (the 100-floe pile)
  --report rewrite the document from the last runs in DIR without running them again
  DIR defaults to runs/stability, FILE to docs/stability.md (not written with --only).

For each case: did it finish (status, exit code, the failure message), and from its
diagnostics.csv, observables.csv and summary.json: the largest energy gain (any observable named
*_gain or energy_gain_J), the deepest floe penetration (dem_max_overlap_l0), the largest mean
number-density error (mean_pnd_error), PPE iterations (median / max), DEM sub-steps per step
(max), whether any value was NaN, and the wall time. A case passes when its outcome is the
expected one (stable / refused / stops / stable_or_stops) and nothing is NaN.
"""
import csv
import json
import math
import os
import pathlib
import statistics
import subprocess
import sys
import time
import tomllib

ROOT = pathlib.Path(__file__).resolve().parent.parent


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def column(rows, name):
    out = []
    for r in rows:
        v = r.get(name)
        if v is None or v == "":
            continue
        try:
            out.append(float(v))
        except ValueError:
            pass
    return out


def run_case(case, out_root, floe):
    out = os.path.join(out_root, case["name"])
    cmd = [floe, "run", str(ROOT / case["scene"]), "--out", out, "--overwrite"]
    for s in case.get("set", []):
        cmd += ["--set", s]
    t0 = time.time()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.time() - t0
    os.makedirs(out, exist_ok=True)  # a refused run writes nothing of its own
    with open(os.path.join(out, "floe_output.txt"), "w") as f:
        f.write(f"{proc.returncode}\n{wall}\n{proc.stdout}")
    return measure(case, out)


def measure(case, out):
    """The case's outcome and metrics from its run directory (floe_output.txt and the files)."""
    with open(os.path.join(out, "floe_output.txt")) as f:
        rc = int(f.readline())
        wall = float(f.readline())
        stdout = f.read()
    summary = {}
    if os.path.exists(os.path.join(out, "summary.json")):
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
    diag = read_csv(os.path.join(out, "diagnostics.csv"))
    obs = read_csv(os.path.join(out, "observables.csv"))
    outcome = {0: "stable", 1: "stops", 2: "refused"}.get(rc, f"crash (exit {rc})")
    message = ""
    if rc != 0:
        lines = [line for line in stdout.splitlines() if line.startswith(("floe: numerical failure", "floe: input error"))] or \
            [line for line in stdout.splitlines() if line.startswith("floe:")]
        message = lines[-1] if lines else stdout.strip().splitlines()[-1] if stdout.strip() else ""
        message = message.replace(str(ROOT) + "/", "")
    nan = any(isinstance(v, str) and v.strip().lower() in ("nan", "-nan", "inf", "-inf")
              for r in diag for k, v in r.items() if k not in ("dem_pairs",))
    gains = [max(column(obs, k)) for k in (obs[0].keys() if obs else []) if (k.endswith("_gain") or k == "energy_gain_J") and column(obs, k)]
    energy = column(obs, "energy_J")
    times = column(obs, "t")
    # Growth after the start-up (t >= 0.5 s): the largest rise of the water's energy over its
    # lowest value before, so a slow creep up is caught, not hidden by the start's transient.
    late = None
    if energy and len(times) == len(energy):
        low = math.inf
        for t, e in zip(times, energy):
            if t < 0.5:
                continue
            low = min(low, e)
            late = max(late if late is not None else 0.0, e - low)
    vol = [abs(v) for v in column(obs, "volume_error")]
    ppe = column(diag, "ppe_iterations")
    result = {
        "name": case["name"], "expect": case["expect"], "outcome": outcome, "message": message,
        "steps": summary.get("steps"), "simulated_s": summary.get("simulated_time_s"), "wall_s": wall,
        "energy_gain": max(gains) if gains else None,
        "energy_gain_rel": (max(gains) / abs(energy[0]) if gains and energy and energy[0] else None),
        "late_growth": late,
        "max_overlap_l0": max(column(diag, "dem_max_overlap_l0"), default=None),
        "max_pnd_error": max(column(diag, "mean_pnd_error"), default=None),
        "max_volume_error": max(vol) if vol else None,
        "ppe_median": statistics.median(ppe) if ppe else None, "ppe_max": max(ppe) if ppe else None,
        "max_substeps": max(column(diag, "dem_substeps"), default=None),
        "nan": nan, "shows": case.get("shows", ""),
    }
    expected = case["expect"]
    ok = (outcome == expected or (expected == "stable_or_stops" and outcome in ("stable", "stops"))) and not nan
    if outcome == "stops" and not message:
        ok = False  # a failure must say what failed
    result["pass"] = ok
    return result


def fmt(v, spec):
    if v is None:
        return "—"
    if isinstance(v, float) and math.isnan(v):
        return "NaN"
    return format(v, spec)


def write_doc(path, results, commit):
    lines = [
        "# Stability on stiff and extreme cases", "",
        "Regenerated by `tools/stability.py --all` from `scenes/stability/suite.toml` (each case: a",
        "scene and `--set` overrides). The cheap cases are asserted in `tests/stability/`.",
        f"Machine: {os.cpu_count()} cores; commit {commit}; {time.strftime('%Y-%m-%d', time.gmtime())}.", "",
        "Columns: outcome (stable = finished; stops = numerical failure, exit 1; refused = input error,",
        "exit 2), the largest energy gain (J; J/m in 2D; for the water relative to its energy at t = 0),",
        "the deepest floe penetration (l0), the largest mean number-density error, PPE iterations",
        "(median / max), DEM sub-steps per fluid step (max), wall time.", "",
        "| case | expect | outcome | pass | energy gain | overlap [l0] | pnd error | volume error | PPE it. | sub-steps | wall [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        gain = fmt(r["energy_gain"], ".3g") + (f" ({r['energy_gain_rel']:.2%})" if r["energy_gain_rel"] is not None else "")
        if r.get("late_growth") is not None:
            gain += f"; after 0.5 s {r['late_growth']:.3g}"
        ppe = "—" if r["ppe_median"] is None else f"{r['ppe_median']:.0f} / {r['ppe_max']:.0f}"
        lines.append(f"| `{r['name']}` | {r['expect']} | {r['outcome']} | {'yes' if r['pass'] else '**no**'} | {gain} | "
                     f"{fmt(r['max_overlap_l0'], '.3g')} | {fmt(r['max_pnd_error'], '.3g')} | {fmt(r['max_volume_error'], '.2%')} | "
                     f"{ppe} | {fmt(r['max_substeps'], '.0f')} | {r['wall_s']:.1f} |")
    lines += ["", "What each case shows:", ""]
    for r in results:
        extra = f" — {r['message']}" if r["message"] else ""
        lines.append(f"- `{r['name']}`: {r['shows']}{extra}")
    lines += ["", "The limits floe holds (each a clear message naming step, time, system and particle or body):", "",
              "- a fixed `[time] dt` above C_r l0 / u_max is refused at load (exit 2); the adaptive dt follows",
              "  C_r l0 / max(u_max, max|u|) every step, and a fixed dt that lets max|u| dt exceed l0 stops the run;",
              "- the DEM sub-step follows Eq. 33 every fluid step over the pairs that can touch; a hand-given",
              "  `substep` breaking Eq. 33 is refused at load; more than `max_substeps` (1e5) in one step, or a",
              "  penetration deeper than 0.5 l0, stops the run naming the bodies;",
              "- a particle leaving `[domain]` or a non-finite position or velocity stops the run; the PPE not",
              "  converging within `max_iterations` stops it with its residual;",
              "- every stop writes summary.json (status failed) and a last snapshot, exit 1."]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    args = sys.argv[1:]
    suite_path = next((a for a in args if a.endswith(".toml")), str(ROOT / "scenes" / "stability" / "suite.toml"))
    only = None
    if "--only" in args:
        only = set(args[args.index("--only") + 1].split(","))
    out = args[args.index("--out") + 1] if "--out" in args else str(ROOT / "runs" / "stability")
    doc = args[args.index("--doc") + 1] if "--doc" in args else str(ROOT / "docs" / "stability.md")
    floe = str(ROOT / "build" / "floe")
    with open(suite_path, "rb") as f:
        suite = tomllib.load(f)
    cases = [c for c in suite["case"] if (only is None or c["name"] in only) and ("--all" in args or not c.get("expensive") or only)]
    if only and len(cases) != len(only):
        sys.exit(f"stability: no case named {sorted(only - {c['name'] for c in cases})} in {suite_path}")
    os.makedirs(out, exist_ok=True)
    results = []
    for c in cases:
        if "--report" in args:  # the metrics of the last runs, without running again
            results.append(measure(c, os.path.join(out, c["name"])))
            continue
        print(f"[stability] {c['name']} ...", flush=True)
        r = run_case(c, out, floe)
        results.append(r)
        print(f"    {r['outcome']}{' (' + r['message'] + ')' if r['message'] else ''}; pass {r['pass']}; gain {r['energy_gain']}; "
              f"overlap {r['max_overlap_l0']}; pnd {r['max_pnd_error']}; ppe {r['ppe_max']}; substeps {r['max_substeps']}; "
              f"{r['wall_s']:.1f} s", flush=True)
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    if only is None:
        commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], stdout=subprocess.PIPE, text=True).stdout.strip()
        write_doc(doc, results, commit)
        print("wrote", doc)
    sys.exit(0 if all(r["pass"] for r in results) else 1)


if __name__ == "__main__":
    main()
