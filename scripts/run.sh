#!/usr/bin/env bash
# README's main command: installs dependencies, builds, checks the DEM core
# on the thesis's single-particle cases, then runs the built-in default
# study (S3 loading chute, smooth vs bionic group 2, fast fidelity) into
# out/default (report.md, summary.json, plots, VTK, STL).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
BIN=./"${BUILD_DIR:-build}"/bionicwear
OUT=${OUT:-out/default}
"$BIN" verify
"$BIN" analytic roberts-chute
"$BIN" study studies/default.toml -o "$OUT" "$@"
echo "main job done: $OUT/report.md"
