#!/usr/bin/env bash
# Fuzzes the scene loader and the --set parser, then the resume path (libFuzzer + ASan + UBSan,
# clang), each for SECONDS:
#   tests/fuzz/run.sh [SECONDS] [more libFuzzer flags, e.g. -jobs=2 -workers=2]
# Seeds: every shipped scene (scenes/**.toml, copied at each run so the corpus never drifts)
# and the inputs in tests/fuzz/corpus/ (--set examples and every input that once failed).
# New inputs collect in build-fuzz/fuzz/corpus; a finding is written to build-fuzz/fuzz/findings/
# and the script exits non-zero. Commit a finding to tests/fuzz/corpus/ once it is fixed.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-600}
shift || true
build=${FLOE_FUZZ_BUILD:-build-fuzz}
mkdir -p "$build"  # the configure log goes inside the build folder, never beside the sources
cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DFLOE_FUZZ=ON \
  -DFLOE_BUILD_TESTS=OFF -DFLOE_BUILD_BENCH=OFF > "$build/configure.log"
cmake --build "$build" -j"$(nproc)" --target fuzz_scene fuzz_resume
work="$build/fuzz"
rm -rf "$work/seeds"
mkdir -p "$work/corpus" "$work/seeds" "$work/findings"
find scenes -name '*.toml' | while read -r f; do cp "$f" "$work/seeds/${f//\//_}"; done
# -timeout: no input may take 10 s (a hang is a finding); -rss_limit_mb: nor 2 GB (the fuzz
# target plans for 64 MB of particles, so more is a leak or a missed estimate).
ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  "$build/tests/fuzz/fuzz_scene" "$work/corpus" "$work/seeds" tests/fuzz/corpus \
  -dict=tests/fuzz/toml.dict -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
  -artifact_prefix="$work/findings/" -print_final_stats=1 "$@"

# The resume path: seeds in tests/fuzz/corpus_resume/ (the first byte picks the file replaced,
# fuzz_resume.cpp); each input resumes a damaged copy of a small run.
mkdir -p "$work/corpus_resume"
ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  "$build/tests/fuzz/fuzz_resume" "$work/corpus_resume" tests/fuzz/corpus_resume \
  -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 -max_len=65536 \
  -artifact_prefix="$work/findings/resume-" -print_final_stats=1 "$@"
