#!/usr/bin/env bash
# Configures and builds bionicwear (Release) into ./build.
# Peak memory: CGAL translation units take ~2 GB each; jobs = cores.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j "${JOBS:-$(nproc)}"
