#!/usr/bin/env bash
# Regenerates the figures shown in README (docs/figures/) from fresh analyses of the problem files.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
BUILD_DIR=${COORDKIT_BUILD_DIR:-build}
mkdir -p docs/figures
for f in data/paper/static.yaml data/paper/dynamic_T6.yaml data/paper/dynamic_T10.yaml data/robots/swap_2d.yaml; do
  name=$(basename "$f" .yaml)
  "$BUILD_DIR/app/coordkit" analyze "$f" --out "out/$name" --plots --quiet
  for png in out/"$name"/*.png; do
    cp "$png" "docs/figures/${name}_$(basename "$png")"
  done
done
# The robot gallery: the first page of paths (uncoordinated solutions first) of each scenario.
for f in data/robots/four_drones_swap.yaml data/robots/doorway_unicycles.yaml data/robots/highway_merge.yaml; do
  name=$(basename "$f" .yaml)
  "$BUILD_DIR/app/coordkit" analyze "$f" --out "out/$name" --plots --quiet
  cp "out/$name/robots.png" "docs/figures/${name}_robots.png"
done
ls docs/figures
