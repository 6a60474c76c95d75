#!/usr/bin/python3
"""Error against run time: runs one scene over ladders of knobs and measures each run's error.

Usage: tools/study.py STUDY.toml [--out DIR] [--floe PATH] [--threads N] [--knob NAME]
  DIR defaults to runs/studies/<study name>; PATH to build/floe next to this script;
  --knob runs only that ladder (its report then covers only it).

A study file (TOML; see scenes/studies/*.toml):
  name = "hydrostatic_2d"
  scene = "scenes/hydrostatic_2d.toml"        # relative to the repository root
  set = ["end_time=1.0"]                      # overrides for every run
  target_error = 0.01                         # "the cheapest run within this error"
  [[knob]]                                    # one ladder: the other knobs stay at the scene's
  name = "spacing"                            #   values plus this knob's `base` overrides
  key = "spacing"                             # the --set key it varies
  values = [0.01, 0.005, 0.0025]              # coarse to fine
  base = ["time.courant=0.2"]                 # optional overrides for this ladder's runs
  [[reference]]                               # one per observable compared
  observable = "p_bed_Pa"                     # a key of summary.json "observables" ...
  value = 1471.5                              # ... against this number (its mean over the output
  average_from = 0.5                          #   times t >= average_from if given, up to
  # average_to = 1.0                          #   average_to if given; or its least-squares
  # slope_from = 0.1, slope_to = 0.2          #   rate of change over [slope_from, slope_to]), or
  # csv = "../shared/validation/FILE.csv"     # ... observables.csv's column against a curve:
  # x = "T", y = "Z"                          #   reference columns; t = x * x_scale,
  # x_scale = 0.0539, y_scale = 0.05715       #   value = y * y_scale; x_min / x_max bound it
  source = "rho g h"                          # where the reference comes from (for the report)

Error: |floe - reference| / |reference| for a value; for a curve, the RMS over the reference
points inside the run of the relative difference (floe interpolated at the reference times).

Writes DIR/study.csv (one row per run and observable: knob, value, observable, floe, reference,
error, wall_s, particles, steps, status), DIR/study.png (log-log error against wall time, one
line per knob and observable) and DIR/study.md (per ladder: the observed order between
neighbouring rungs p = log(e_i / e_i+1) / log(k_i / k_i+1), the cheapest run within
target_error, and where the error stops falling: the modelling floor).
"""
import csv
import datetime
import json
import math
import os
import pathlib
import subprocess
import sys
import time
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent


def fail(msg):
    sys.exit(f"study: {msg}")


def read_study(path):
    try:
        with open(path, "rb") as f:
            s = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{path}: {e}")
    for key in ("name", "scene", "knob", "reference"):
        if key not in s:
            fail(f"{path}: missing key '{key}' (accepted: name, scene, set, target_error, [[knob]], [[reference]])")
    unknown = set(s) - {"name", "scene", "set", "target_error", "knob", "reference", "description"}
    if unknown:
        fail(f"{path}: unknown key(s) {sorted(unknown)} (accepted: name, scene, set, target_error, description, knob, reference)")
    for i, k in enumerate(s["knob"]):
        for key in ("name", "key", "values"):
            if key not in k:
                fail(f"{path}: knob[{i}] needs '{key}'")
        if not k["values"]:
            fail(f"{path}: knob[{i}].values is empty")
    for i, r in enumerate(s["reference"]):
        if "observable" not in r or ("value" in r) == ("csv" in r):
            fail(f"{path}: reference[{i}] needs 'observable' and exactly one of 'value' and 'csv'")
        if ("slope_from" in r) != ("slope_to" in r):
            fail(f"{path}: reference[{i}] needs both 'slope_from' and 'slope_to' (the window of the rate, s)")
    return s


def read_csv(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#") and line.strip()]
    return list(csv.DictReader(lines))


def interpolate(xs, ys, x):
    if not xs or x < xs[0] or x > xs[-1]:
        return None
    for i in range(1, len(xs)):
        if xs[i] >= x:
            w = (x - xs[i - 1]) / (xs[i] - xs[i - 1]) if xs[i] > xs[i - 1] else 0.0
            return ys[i - 1] + w * (ys[i] - ys[i - 1])
    return ys[-1]


def error_of(ref, run_dir, summary, study_dir):
    name = ref["observable"]
    if "value" in ref and "slope_from" in ref:
        rows = [r for r in read_csv(os.path.join(run_dir, "observables.csv"))
                if ref["slope_from"] <= float(r["t"]) <= ref["slope_to"]]
        if len(rows) < 2 or name not in rows[0]:
            return None, None
        ts = [float(r["t"]) for r in rows]
        vs = [float(r[name]) for r in rows]
        tm, vm = sum(ts) / len(ts), sum(vs) / len(vs)
        den = sum((t - tm) ** 2 for t in ts)
        v = sum((t - tm) * (x - vm) for t, x in zip(ts, vs)) / den  # least-squares rate
        return v, abs(v - ref["value"]) / abs(ref["value"])
    if "value" in ref and "average_from" in ref:
        t_to = ref.get("average_to", math.inf)
        rows = [r for r in read_csv(os.path.join(run_dir, "observables.csv"))
                if ref["average_from"] <= float(r["t"]) <= t_to]
        if not rows or name not in rows[0]:
            return None, None
        v = sum(float(r[name]) for r in rows) / len(rows)
        return v, abs(v - ref["value"]) / abs(ref["value"])
    if "value" in ref:
        v = summary.get("observables", {}).get(name)
        if v is None:
            return None, None
        return v, abs(v - ref["value"]) / abs(ref["value"])
    rows = read_csv(os.path.join(run_dir, "observables.csv"))
    if not rows or name not in rows[0]:
        return None, None
    ts = [float(r["t"]) for r in rows]
    vs = [float(r[name]) for r in rows]
    curve = read_csv((ROOT / ref["csv"]) if not os.path.isabs(ref["csv"]) else ref["csv"])
    sq, n = 0.0, 0
    for r in curve:
        x = float(r[ref["x"]]) * ref.get("x_scale", 1.0)
        if x < ref.get("x_min", -math.inf) or x > ref.get("x_max", math.inf):
            continue
        v = interpolate(ts, vs, x)
        if v is None:
            continue
        y = float(r[ref["y"]]) * ref.get("y_scale", 1.0)
        sq += ((v - y) / y) ** 2
        n += 1
    if n == 0:
        return None, None
    return vs[-1], math.sqrt(sq / n)


def run_one(floe, scene, overrides, out, threads):
    cmd = [floe, "run", str(ROOT / scene), "--out", out, "--overwrite", "--threads", str(threads)]
    for o in overrides:
        cmd += ["--set", o]
    t0 = time.time()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    summary_path = os.path.join(out, "summary.json")
    summary = json.load(open(summary_path)) if os.path.exists(summary_path) else {}
    if proc.returncode == 2:
        fail(f"floe refused the scene with {overrides}:\n{proc.stdout[-2000:]}")
    return summary, time.time() - t0, proc.returncode


def main():
    args = sys.argv[1:]
    if not args or args[0].startswith("-"):
        sys.exit(__doc__)
    opts = {"--out": None, "--floe": str(ROOT / "build" / "floe"), "--threads": "2", "--knob": None}
    for i, a in enumerate(args[1:]):
        if a in opts:
            if i + 2 >= len(args):
                fail(f"{a} needs a value")
            opts[a] = args[i + 2]
    study = read_study(args[0])
    if opts["--knob"] is not None:
        names = [k["name"] for k in study["knob"]]
        if opts["--knob"] not in names:
            fail(f"{args[0]}: no knob '{opts['--knob']}' (the study's knobs: {', '.join(names)})")
        study["knob"] = [k for k in study["knob"] if k["name"] == opts["--knob"]]
    out = opts["--out"] or str(ROOT / "runs" / "studies" / study["name"])
    os.makedirs(out, exist_ok=True)
    rows = []
    for knob in study["knob"]:
        for value in knob["values"]:
            tag = f"{knob['name']}={value:g}" if isinstance(value, (int, float)) else f"{knob['name']}={value}"
            run_dir = os.path.join(out, tag.replace("=", "_"))
            overrides = list(study.get("set", [])) + list(knob.get("base", [])) + [f"{knob['key']}={value}"]
            print(f"[{study['name']}] {tag} ...", flush=True)
            summary, wall, rc = run_one(opts["--floe"], study["scene"], overrides, run_dir, opts["--threads"])
            for ref in study["reference"]:
                v, e = error_of(ref, run_dir, summary, out) if summary else (None, None)
                rows.append({"knob": knob["name"], "value": value, "observable": ref["observable"], "floe": v,
                             "reference": ref.get("value", ref.get("csv")), "error": e,
                             "wall_s": summary.get("wall_time_s", wall), "particles": summary.get("particles", {}).get("total"),
                             "steps": summary.get("steps"), "status": summary.get("status", f"exit {rc}")})
                print(f"    {ref['observable']}: floe {v}, error {e}, wall {rows[-1]['wall_s']:.1f} s", flush=True)
    with open(os.path.join(out, "study.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    write_plot(out, study, rows)
    write_summary(out, study, rows)
    print("wrote", os.path.join(out, "study.csv"), os.path.join(out, "study.png"), os.path.join(out, "study.md"))


def ladders(rows):
    out = {}
    for r in rows:
        out.setdefault((r["knob"], r["observable"]), []).append(r)
    return out


def write_plot(out, study, rows):
    fig, ax = plt.subplots(figsize=(7, 5))
    for (knob, obs), rs in ladders(rows).items():
        pts = [(r["wall_s"], r["error"], r["value"]) for r in rs if r["error"] is not None and r["error"] > 0]
        if not pts:
            continue
        (line,) = ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=f"{obs} vs {knob}")
        for wall, err, value in pts:
            ax.annotate(f"{value:g}", (wall, err), fontsize=7, textcoords="offset points", xytext=(3, 3), color=line.get_color())
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("relative error")
    ax.set_title(f"{study['name']}: error against run time", fontsize=10)
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "study.png"), dpi=120)
    plt.close(fig)


def commit():
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def write_summary(out, study, rows):
    target = study.get("target_error")
    lines = [f"## {study['name']}", "", study.get("description", "").strip(), "",
             f"Scene `{study['scene']}`, overrides `{' '.join(study.get('set', [])) or 'none'}`; run at commit "
             f"{commit()} on {datetime.date.today().isoformat()}, {os.cpu_count()} cores.", ""]
    refs = {r["observable"]: r for r in study["reference"]}
    for (knob, obs), rs in ladders(rows).items():
        ref = refs[obs]
        src = ref.get("source", "")
        lines += [f"**{obs} against {ref.get('value', ref.get('csv'))}** ({src}), varying `{knob}`:", "",
                  "| " + knob + " | floe | error | wall [s] | particles | status |", "|---|---|---|---|---|---|"]
        for r in rs:
            floe = "—" if r["floe"] is None else f"{r['floe']:.6g}"
            err = "—" if r["error"] is None else f"{r['error']:.3g}"
            lines.append(f"| {r['value']:g} | {floe} | {err} | {r['wall_s']:.1f} | {r['particles']} | {r['status']} |")
        orders = []
        for a, b in zip(rs, rs[1:]):
            if a["error"] and b["error"] and isinstance(a["value"], (int, float)) and a["value"] != b["value"] and a["value"] > 0 and b["value"] > 0:
                orders.append(math.log(a["error"] / b["error"]) / math.log(a["value"] / b["value"]))
        notes = []
        if orders:
            notes.append("observed order between neighbouring rungs: " + ", ".join(f"{p:.2f}" for p in orders))
        ok = [r for r in rs if r["error"] is not None]
        if target is not None:
            within = [r for r in ok if r["error"] <= target]
            if within:
                best = min(within, key=lambda r: r["wall_s"])
                notes.append(f"cheapest run within {target:g}: {knob} = {best['value']:g} ({best['error']:.3g} in {best['wall_s']:.1f} s)")
            else:
                notes.append(f"no run within {target:g}")
        floor = next((i for i in range(1, len(ok)) if ok[i]["error"] > 0.8 * ok[i - 1]["error"]), None)
        if floor is not None:
            notes.append(f"the error stops falling at {knob} = {ok[floor]['value']:g} (error {ok[floor]['error']:.3g}): "
                         "the modelling floor for this knob, or another knob's error dominating")
        elif len(ok) > 1:
            notes.append("the error still falls at the last rung: no floor reached")
        lines += [""] + [f"- {n}" for n in notes] + [""]
    lines.append(f"![error against wall time](study.png)")
    with open(os.path.join(out, "study.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
