#!/bin/sh
# Ctrl-C on a run on 2 ranks, then `floe resume` on 2 ranks: the ranks agree on the stop, each
# writes its checkpoint, the run ends "interrupted"; resumed, it gives the digits of the run that
# was never stopped (observables.csv and bodies.csv byte for byte). Usage (from ctest):
#   interrupt_resume.sh MPIEXEC FLOE SCENE
set -u
mpiexec=$1 floe=$2 scene=$3
run="$mpiexec -n 2 --oversubscribe --allow-run-as-root"
opts="--set end_time=0.3 --set output.checkpoint_every=0 --threads 1 --quiet --overwrite"
rm -rf mpi_int_full mpi_int_part
$run "$floe" run "$scene" $opts --out mpi_int_full || { echo "FAIL: the straight run"; exit 1; }
$run "$floe" run "$scene" $opts --out mpi_int_part &
p=$!
# SIGINT once the run is past 0.1 s (an observables row at t = 0.1x).
while ! grep -q '^0\.1[0-9]*,' mpi_int_part/observables.csv 2>/dev/null; do sleep 0.05; done
kill -INT $p
wait $p
grep -q '"status": "interrupted"' mpi_int_part/summary.json || { echo "FAIL: not interrupted"; cat mpi_int_part/summary.json; exit 1; }
for r in 000 001; do
  [ -f mpi_int_part/checkpoint.rank$r.h5 ] || { echo "FAIL: no checkpoint of rank $r"; exit 1; }
done
$run "$floe" resume mpi_int_part --threads 1 --quiet || { echo "FAIL: the resume"; exit 1; }
grep -q '"resumed_from_step"' mpi_int_part/summary.json || { echo "FAIL: not resumed"; exit 1; }
for f in observables.csv bodies.csv; do
  cmp mpi_int_full/$f mpi_int_part/$f || { echo "FAIL: $f differs"; exit 1; }
done
echo "interrupted at step $(grep -o "\"resumed_from_step\": [0-9]*" mpi_int_part/summary.json | grep -o "[0-9]*$"), resumed: the same digits"
