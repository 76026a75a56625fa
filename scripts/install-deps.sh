#!/usr/bin/env bash
# Installs bionicwear's build and run dependencies from Debian 12 packages.
# Idempotent and non-interactive; run as root (or with sudo available).
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build git pkg-config
  libcgal-dev            # surface meshes, polygon-mesh processing, AABB trees
  libopenvdb-dev libboost-iostreams-dev libtbb-dev   # level-set union of bumps
  libnlopt-cxx-dev       # optimisation algorithms
  libpagmo-dev           # population / multi-objective optimisers (NSGA-II, pso_gen, gaco), hypervolume
  libmuparser-dev        # expression objectives and constraints (objective = "expression")
  zlib1g-dev             # CRC-32 of DEM checkpoints
  libeigen3-dev          # small dense linear algebra
  libopenmpi-dev openmpi-bin   # distributed sweeps
  libtomlplusplus-dev    # study/design files
  nlohmann-json3-dev     # JSON output
  libcli11-dev           # command line
  libfmt-dev libspdlog-dev     # formatting, logging
  libgtest-dev libbenchmark-dev  # tests, micro-benchmarks
  gnuplot-nox            # report plots (PNG/SVG)
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
