#!/usr/bin/env bash
# The main job: builds if needed, then reproduces the paper's analysis from data/paper/:
# one report per problem in out/<problem>/report.json and a summary table on stdout.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
BUILD_DIR=${COORDKIT_BUILD_DIR:-build}
for f in data/paper/static.yaml data/paper/remark_quadratic.yaml data/paper/dynamic_T6.yaml data/paper/dynamic_T10.yaml; do
  name=$(basename "$f" .yaml)
  echo "== $f"
  "$BUILD_DIR/app/coordkit" analyze "$f" --out "out/$name"
  echo
done
