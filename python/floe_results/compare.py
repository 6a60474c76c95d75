"""Two runs of the same scene compared particle by particle at one snapshot time.

    import floe_results
    d = floe_results.difference("runs/tol1e-8", "runs/tol1e-10", t=0.05)
    d["fluid"]["rms_dx"]      # [m] root mean square of |x_a - x_b| over the fluid particles

For a study of what a setting does to the flow (a solver tolerance, a perturbation at round-off):
end observables of a chaotic flow scatter by the flow's own amplification, while the fields a
short stretch into the run still show each setting's effect apart from that scatter.

From the shell: ``python3 -m floe_results.compare RUN_A RUN_B [--t T]`` prints one row per kind.
"""
import argparse
import sys

import numpy as np

from floe_results.run import Run, load


def _as_run(run):
    return run if isinstance(run, Run) else load(run)


def difference(a, b, t):
    """Per particle kind, how far run ``b``'s particles are from run ``a``'s at the snapshot nearest t.

    Returns {"time": snapshot time [s], kind: {"n", "rms_dx", "max_dx" [m], "rms_dp", "max_dp" [Pa],
    "rms_p" [Pa], the rms pressure of ``a`` (a scale for rms_dp)}}; the pressure entries only where
    the snapshot has a pressure column. Particles are matched by particle id, so the two runs must
    hold the same particles (the same scene at the same spacing): ValueError names the kind
    otherwise, and the two snapshot times when they are not the same output time."""
    a, b = _as_run(a), _as_run(b)
    sa, sb = a.snapshot(t), b.snapshot(t)
    if not np.isclose(sa.time, sb.time, rtol=0, atol=1e-9):
        raise ValueError(f"{a.path} has its snapshot nearest t = {t} s at {sa.time} s, {b.path} at {sb.time} s")
    out = {"time": sa.time}
    for kind in sa:
        if kind not in sb:
            raise ValueError(f"kind {kind!r} is in {a.path} but not in {b.path}")
        pa, pb = sa[kind], sb[kind]
        if len(pa["particle_id"]) != len(pb["particle_id"]) or np.any(pa["particle_id"] != pb["particle_id"]):
            raise ValueError(f"{kind}: {a.path} and {b.path} hold different particles "
                             f"({len(pa['particle_id'])} and {len(pb['particle_id'])}): not the same scene and spacing")
        row = {"n": len(pa["particle_id"])}
        if row["n"]:
            dx = np.linalg.norm(pa["position"] - pb["position"], axis=1)
            row.update(rms_dx=float(np.sqrt(np.mean(dx**2))), max_dx=float(dx.max()))
            if "pressure" in pa and "pressure" in pb:
                dp = np.abs(pa["pressure"] - pb["pressure"])
                row.update(rms_dp=float(np.sqrt(np.mean(dp**2))), max_dp=float(dp.max()),
                           rms_p=float(np.sqrt(np.mean(pa["pressure"] ** 2))))
        out[kind] = row
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m floe_results.compare", description=__doc__.split("\n\n")[0])
    parser.add_argument("run_a")
    parser.add_argument("run_b")
    parser.add_argument("--t", type=float, default=None, help="time [s] (default: the last snapshot of RUN_A)")
    args = parser.parse_args(argv)
    t = args.t if args.t is not None else float(_as_run(args.run_a).times[-1])
    d = difference(args.run_a, args.run_b, t)
    print(f"t = {d['time']:.6g} s")
    print("| kind | particles | rms |dx| [m] | max |dx| [m] | rms |dp| [Pa] | max |dp| [Pa] | rms p [Pa] |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for kind, row in d.items():
        if kind == "time" or not row["n"]:
            continue
        cells = [f"{row[k]:.4g}" if k in row else "" for k in ("rms_dx", "max_dx", "rms_dp", "max_dp", "rms_p")]
        print(f"| {kind} | {row['n']} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
