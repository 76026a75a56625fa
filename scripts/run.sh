#!/usr/bin/env bash
# README's main command: installs dependencies, builds, runs the default study.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
OUT=${OUT:-out/default}
./"${BUILD_DIR:-build}"/bionicwear verify
./"${BUILD_DIR:-build}"/bionicwear analytic roberts-chute
