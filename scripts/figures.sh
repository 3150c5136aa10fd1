#!/usr/bin/env bash
# Regenerates the figures shown in README (docs/figures/) from fresh analyses of the problem files.
# `scripts/figures.sh beyond` redraws only those of "Beyond the paper".
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
BUILD_DIR=${COORDKIT_BUILD_DIR:-build}
mkdir -p docs/figures
if [[ "${1:-all}" != beyond ]]; then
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
fi
# Beyond the paper (README): general-sum coordination on the merge, coalitions of the three
# robots, the price of communication and the cost of miscoordination at T = 10, q from the
# distance between the swapping robots.
beyond() {  # NAME FIGURE FILE [analyze options...]
  local name=$1 figure=$2 file=$3
  shift 3
  "$BUILD_DIR/app/coordkit" analyze "$file" --out "out/beyond_$name" --plots --quiet "$@"
  cp "out/beyond_$name/$figure.png" "docs/figures/beyond_${name}_$figure.png"
}
beyond merge coordinated_p_heatmap data/robots/merge_general_sum.yaml --coordinated-equilibria
beyond two_stage coordinated_p_heatmap data/beyond/two_stage_general_sum.yaml
beyond three_robots coalitions_p data/robots/three_robots.yaml --coalitions pairs
cp out/beyond_three_robots/coalition_a+b+c_p_heatmap.png docs/figures/beyond_three_robots_team_p_heatmap.png
beyond T10 price_of_communication data/paper/dynamic_T10.yaml
cp out/beyond_T10/miscoordination.png docs/figures/beyond_T10_miscoordination.png
beyond three_robots_distance p_heatmap data/robots/three_robots.yaml --nominal-q "exp(-distance)"
cp out/beyond_three_robots/p_heatmap.png docs/figures/beyond_three_robots_p_heatmap.png
ls docs/figures
