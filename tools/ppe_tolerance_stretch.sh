#!/bin/bash
# The PPE tolerance's effect on the flow over a short stretch of a scene, against round-off.
#
# usage: tools/ppe_tolerance_stretch.sh SCENE SPACING END OUT [floe binary]
#        (EVERY=seconds: a snapshot and a table row every EVERY s; default: at END only)
#
# Runs SCENE at SPACING from rest to END seconds four times, two threads each: the PPE solved to
# 1e-10, the same with the fluid density perturbed by a relative 1e-12 (what round-off alone does
# to the flow), and solved to 1e-8 and 1e-6. Then compares every run with the 1e-10 one particle
# by particle at each snapshot (floe_results.difference) and prints one table: the rms and
# largest particle gap, the rms pressure gap (in units of the rms pressure) and the gap of the
# front (the largest fluid x). Over a stretch short enough that the flow has not yet amplified
# round-off into centimetres, a tolerance's effect stands apart from the round-off row;
# docs/validation.md ("The band the solver and round-off leave") uses it to carry the 5 mm
# tolerance study to 2 mm.
set -euo pipefail
scene=$1 spacing=$2 end=$3 out=$4
floe=${5:-build/floe}
every=${EVERY:-$end}
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
run() {  # name, tolerance, extra --set
  local name=$1 tol=$2; shift 2
  [ -f "$out/$name/summary.json" ] && return 0   # kept from an earlier start
  "$floe" run "$scene" --out "$out/$name" --threads 2 --quiet --overwrite \
    --set spacing="$spacing" --set end_time="$end" --set output.snapshot_every="$every" \
    --set system.mps/pressure_poisson.tolerance="$tol" "$@"
}
run t1e-10 1e-10
run t1e-10_rho 1e-10 --set fluid.density=1000.000000001
run t1e-8 1e-8
run t1e-6 1e-6
export PYTHONPATH="$here/python${PYTHONPATH:+:$PYTHONPATH}"
/usr/bin/python3 - "$out" <<'PY'
import sys
import floe_results
out = sys.argv[1]
ref = floe_results.load(f"{out}/t1e-10")
s = ref.summary
print(f"{s['scene']}, l0 = {s['spacing_m']} m, {s['particles']['total']} particles; each run against the 1e-10 one")
print("| t [s] | run | fluid rms dx [m] | fluid max dx [m] | fluid rms dp / rms p | floe rms dx [m] | front x gap [m] |")
print("|---|---|---:|---:|---:|---:|---:|")
for t in ref.times[1:]:
    front_ref = ref.snapshot(t)["fluid"]["position"][:, 0].max()
    for name in ("t1e-10_rho", "t1e-8", "t1e-6"):
        run = floe_results.load(f"{out}/{name}")
        d = floe_results.difference(ref, run, t)
        f, w = d["fluid"], d.get("floe_wall", {})
        front = run.snapshot(t)["fluid"]["position"][:, 0].max() - front_ref
        print(f"| {t:.3g} | {name} | {f['rms_dx']:.3g} | {f['max_dx']:.3g} | {f['rms_dp'] / f['rms_p']:.3g} | "
              f"{w.get('rms_dx', float('nan')):.3g} | {front:+.3g} |")
for name in ("t1e-10", "t1e-10_rho", "t1e-8", "t1e-6"):
    run = floe_results.load(f"{out}/{name}")
    print(f"{name}: {run.diagnostics.ppe_iterations.mean():.1f} PPE it./step over {run.summary['steps']} steps")
PY
