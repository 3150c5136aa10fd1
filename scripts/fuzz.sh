#!/usr/bin/env bash
# Fuzzes the expression parser, the problem-file loader and the report readers with libFuzzer
# (clang, ASan + UBSan; the targets live in scripts/sanitize.sh's build, build-asan): each target
# runs for SECONDS (default 60) from a seed corpus (tests/fuzz/corpus/, every problem file in
# data/, small reports). A crash, a leak, a sanitizer report or an input slower than 10 s fails
# the run and leaves the input in build-asan/findings/ (make it a tests/inputs/hostile/ case).
#   scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
scripts/setup.sh --with-clang --deps-only >/dev/null
source scripts/clang_build.sh
BUILD_DIR=${COORDKIT_FUZZ_DIR:-build-asan}
clang_build "$BUILD_DIR" address,undefined -- fuzz_expression fuzz_problem_file fuzz_report >/dev/null
mkdir -p "$BUILD_DIR/findings" "$BUILD_DIR/corpus/expression" "$BUILD_DIR/corpus/problem" \
  "$BUILD_DIR/corpus/report"
cp tests/fuzz/corpus/expression/* "$BUILD_DIR/corpus/expression/"
cp tests/fuzz/corpus/report/* "$BUILD_DIR/corpus/report/"
cp data/*/*.yaml "$BUILD_DIR/corpus/problem/"
run() {  # target corpus [dictionary]
  local dict=()
  [ -n "${3:-}" ] && dict=(-dict="$3")
  echo "fuzz: $1 for ${seconds} s"
  "$BUILD_DIR/tests/fuzz/$1" "$BUILD_DIR/corpus/$2" "${dict[@]}" -max_total_time="$seconds" \
    -timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$BUILD_DIR/findings/$1-" \
    -print_final_stats=1 >"$BUILD_DIR/findings/$1.log" 2>&1 || {
    tail -n 40 "$BUILD_DIR/findings/$1.log"
    echo "fuzz: $1 found an input that fails (in $BUILD_DIR/findings/)" >&2
    return 1
  }
  tail -n 12 "$BUILD_DIR/findings/$1.log"
}
run fuzz_expression expression tests/fuzz/expression.dict
run fuzz_problem_file problem
run fuzz_report report
