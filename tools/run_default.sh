#!/usr/bin/env bash
# Installs the dependencies (when missing), builds floe (Release) and runs the default scene:
# the paper's dam break with the rising gate, 2D, dry bed (scenes/no_blocks_dry_2d.toml), and
# writes its page, out/no_blocks_dry_2d/report.html (floe report).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
build/floe run scenes/no_blocks_dry_2d.toml --out out/no_blocks_dry_2d --overwrite "$@"
build/floe report out/no_blocks_dry_2d
