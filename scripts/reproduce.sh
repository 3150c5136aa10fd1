#!/usr/bin/env bash
# The main job: builds if needed, then runs the paper's problem files in data/paper/.
# (Until the analysis pipeline lands this checks and compiles every paper problem.)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
BUILD_DIR=${COORDKIT_BUILD_DIR:-build}
"$BUILD_DIR/app/coordkit" check data/paper/*.yaml
