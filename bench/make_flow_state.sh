#!/usr/bin/env bash
# A stored state of the flow for bench/bench_flow.cpp: paper_case1_3d from rest to END (the
# surge, t = 0.3 s by default) at SPACING, snapshots off; the folder's checkpoint is the state
# (taken 25 steps before END: Simulation::kStepsBeforeEnd). Usage:
#   bench/make_flow_state.sh SPACING END OUT       e.g. 0.005 0.3 /tmp/case1_5mm
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
spacing="${1:?spacing [m], e.g. 0.005}" end="${2:-0.3}" out="${3:?output folder}"
floe="${FLOE:-$here/build/floe}"
"$floe" run "$here/scenes/paper_case1_3d.toml" --set spacing="$spacing" --set end_time="$end" \
  --set output.snapshots=false --out "$out" --threads "${THREADS:-2}"
echo "state: $out/checkpoint.h5 (FLOE_FLOW_STATE=$out build/bench/bench_flow)"
