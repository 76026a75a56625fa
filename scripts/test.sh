#!/usr/bin/env bash
# README's test command: installs dependencies, builds, runs the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
cd "${BUILD_DIR:-build}"
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}  # ctest runs suites in parallel: do not spin at barriers
ctest --output-on-failure -j "${JOBS:-$(nproc)}"
