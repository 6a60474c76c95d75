#!/usr/bin/python3
"""Report of a finished `floe ensemble` (its --out folder) against the paper.

Usage: tools/ensemble_report.py DIR
Writes into DIR:
  report_bands.png  every block's x(t) - x(0) over the members as bands: min-max (light),
                    10-90 % (dark) and the median (line); the paper's numbers marked as
                    tools/paper_report.py marks them (experiment: a bar over its range at its
                    time; model: a dot)
  report.md         per observable the statistics of ensemble.json beside the paper's range,
                    whether the range and the ensemble's min-max overlap, and, per sampled number,
                    its rank correlation with each observable the paper gives (which perturbation
                    moves the result within this ensemble)
Members that did not finish are listed and left out.
"""
import csv
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import paper_report  # noqa: E402  (TARGETS, case_of, read_bodies)

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_ensemble(folder):
    with open(os.path.join(folder, "ensemble.json")) as f:
        info = json.load(f)
    with open(os.path.join(folder, "ensemble.csv")) as f:
        rows = list(csv.DictReader(f))
    return info, rows


def scene_name(folder, rows):
    for r in rows:
        path = os.path.join(folder, "member_%03d" % int(r["member"]), "summary.json")
        if os.path.exists(path):
            with open(path) as f:
                return json.load(f).get("scene")
    return None


def bands(folder, rows):
    """label -> (t, min, q10, q50, q90, max) of x - x0 over the finished members."""
    per_label = {}
    for r in rows:
        if r["status"] != "done":
            continue
        series = paper_report.read_bodies(os.path.join(folder, "member_%03d" % int(r["member"])))
        for label, s in series.items():
            per_label.setdefault(label, []).append((np.array(s["t"]), np.array(s["x"]) - s["x"][0]))
    out = {}
    for label, runs in per_label.items():
        t = runs[0][0]
        x = np.array([np.interp(t, rt, rx) for rt, rx in runs])
        q = np.quantile(x, [0.0, 0.1, 0.5, 0.9, 1.0], axis=0)  # numpy's linear rule, as ensemble.json
        out[label] = (t, *q)
    return out


def rank(values):
    order = np.argsort(values, kind="stable")
    r = np.empty(len(values))
    r[order] = np.arange(len(values))
    return r


def spearman(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3 or np.ptp(a[ok]) == 0 or np.ptp(b[ok]) == 0:
        return float("nan")
    return float(np.corrcoef(rank(a[ok]), rank(b[ok]))[0, 1])


def main():
    if len(sys.argv) != 2 or not os.path.isdir(sys.argv[1]):
        sys.exit("usage: tools/ensemble_report.py DIR (the --out of a finished floe ensemble)")
    folder = sys.argv[1]
    info, rows = read_ensemble(folder)
    scene = scene_name(folder, rows)
    known = paper_report.case_of(scene)
    targets = paper_report.TARGETS.get(known[0], []) if known else []
    done = [r for r in rows if r["status"] == "done"]
    title = "%s: %d of %d members, seed %s" % (scene, len(done), len(rows), info["seed"])

    b = bands(folder, rows)
    fig, ax = plt.subplots(figsize=(8, 5))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (label, (t, lo, q10, q50, q90, hi)) in enumerate(sorted(b.items())):
        c = colours[k % len(colours)]
        ax.fill_between(t, lo, hi, color=c, alpha=0.15, lw=0)
        ax.fill_between(t, q10, q90, color=c, alpha=0.35, lw=0)
        ax.plot(t, q50, color=c, lw=1.5, label=label)
    for obs, exp, model, t_model, t_exp in targets:
        if not obs.startswith("max_dx_"):
            continue
        label = obs[len("max_dx_"):]
        if exp:
            te = t_exp if t_exp else 1.5
            if exp[0] == exp[1]:  # one number ("about 0.18 m"): a diamond
                ax.plot([te], [exp[0]], "kD", ms=6)
            else:
                ax.plot([te, te], exp, color="k", lw=3, solid_capstyle="butt")
            ax.annotate("exp. %s" % label, (te, exp[1]), textcoords="offset points", xytext=(4, 2), fontsize=8)
        if model is not None:
            ax.plot([t_model], [model], "ko", ms=5, mfc="none")
            ax.annotate("paper model %s" % label, (t_model, model), textcoords="offset points", xytext=(4, -10),
                        fontsize=8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x - x0 [m]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "report_bands.png"), dpi=120)

    stats = info.get("statistics", {})
    lines = ["# Ensemble report: %s" % title, "",
             "Varied: " + "; ".join("`%s` %s %s %g%s" % (v["key"], v["distribution"], v["mode"], v["width"],
                                                          " bounds %s" % v["bounds"] if "bounds" in v else "")
                                    for v in info.get("vary", [])),
             "", "![bands](report_bands.png)", "",
             "| observable | n | mean | sd | min | 10 % | 50 % | 90 % | max | paper experiment | paper model | overlap |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    given = {obs: (exp, model) for obs, exp, model, _, _ in targets}
    for name, s in stats.items():
        exp, model = given.get(name, (None, None))
        overlap = ""
        if exp and s["min"] is not None:
            overlap = "yes" if s["min"] <= exp[1] and s["max"] >= exp[0] else "no"
        cell = lambda v: "" if v is None else "%.4g" % v  # noqa: E731
        lines.append("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            name, s["n"], cell(s["mean"]), cell(s["sd"]), cell(s["min"]), cell(s["q10"]), cell(s["q50"]),
            cell(s["q90"]), cell(s["max"]), ("%.3g" % exp[0] if exp[0] == exp[1] else "%.3g-%.3g" % exp) if exp else "", cell(model), overlap))
    sampled = [k for k in rows[0].keys() if k not in ("member", "status") and k not in stats] if rows else []
    watched = [n for n in stats if n in given] or list(stats)[:4]
    if done and sampled:
        lines += ["", "Rank (Spearman) correlation of each sampled number with the observables, over the finished members:",
                  "", "| sampled | " + " | ".join(watched) + " |", "|---" * (len(watched) + 1) + "|"]
        for k in sampled:
            xs = [float(r[k]) for r in done]
            if min(xs) == max(xs):
                continue  # a number the draws leave as it is (0 scaled)
            lines.append("| `%s` | " % k + " | ".join("%.2f" % spearman(xs, [float(r[n]) for r in done]) for n in watched)
                         + " |")
    failed = [r for r in rows if r["status"] != "done"]
    if failed:
        lines += ["", "Not finished: " + ", ".join("member %s (%s)" % (r["member"], r["status"]) for r in failed)]
    with open(os.path.join(folder, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote %s/report_bands.png and %s/report.md" % (folder, folder))


if __name__ == "__main__":
    main()
