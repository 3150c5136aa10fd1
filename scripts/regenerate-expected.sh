#!/usr/bin/env bash
# Regenerates, on purpose, the expected outcome stored beside every problem file in data/
# (FILE.yaml -> FILE.expected.json) from fresh analyses, and prints what changed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >/dev/null
BUILD_DIR=${COORDKIT_BUILD_DIR:-build}
for f in data/paper/*.yaml data/robots/*.yaml data/mcp/*.yaml data/gnep/*.yaml; do
  if grep -q '^kind: mcp' "$f"; then continue; fi  # plain MCPs go through coordkit solve
  out="out/regression/$(basename "$f" .yaml)"
  # --checks: regress --update writes an expected outcome only when every cross-check passed.
  "$BUILD_DIR/app/coordkit" analyze "$f" --quiet --checks --out "$out"
  "$BUILD_DIR/app/coordkit" regress "$out/report.json" "${f%.yaml}.expected.json" --update
done
