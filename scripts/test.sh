#!/usr/bin/env bash
# Builds (installing missing packages first) and runs every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
# The benchmarks are built too (always compilable), not run.
COORDKIT_CMAKE_ARGS="${COORDKIT_CMAKE_ARGS:-} -DCOORDKIT_BUILD_BENCH=ON" scripts/setup.sh
BUILD_DIR=${COORDKIT_BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)"
