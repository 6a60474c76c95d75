#!/usr/bin/env bash
# Installs floe's build dependencies from Debian's packages, only when one is missing.
# Usage: tools/install_deps.sh [--mpi | --fuzz | --browser]   (runs apt-get through sudo when not root)
#   --mpi: also OpenMPI and hypre, for the -DFLOE_MPI=ON build
#   --fuzz: also clang with its libFuzzer runtime, for tests/fuzz/run.sh
#   --browser: also Chromium, which opens the pages of `floe report` in its test (tests/python)
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config
          libtbb-dev libeigen3-dev libhdf5-dev libfmt-dev doctest-dev libbenchmark-dev
          libtomlplusplus-dev libcli11-dev
          python3 python3-numpy python3-matplotlib python3-h5py python3-pandas python3-pip)
if [ "${1:-}" = "--mpi" ]; then packages+=(libopenmpi-dev openmpi-bin libhypre-dev); fi
if [ "${1:-}" = "--fuzz" ]; then packages+=(clang libclang-rt-dev); fi
if [ "${1:-}" = "--browser" ]; then packages+=(chromium); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then exit 0; fi
echo "installing: ${missing[*]}"
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo_cmd apt-get update -qq
$sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
