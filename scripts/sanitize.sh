#!/usr/bin/env bash
# The test suite under sanitizers (clang), in its own build directory:
#   scripts/sanitize.sh           ASan + UBSan over the whole suite, build-asan
#   scripts/sanitize.sh thread    TSan over the multithreaded tests, build-tsan
# Any report fails the test that triggered it.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-address,undefined}
scripts/setup.sh --with-clang --deps-only >/dev/null
source scripts/clang_build.sh
if [ "$kind" = thread ]; then
  dir=${COORDKIT_SANITIZE_DIR:-build-tsan}
  # The pool, the multistart, threaded classification, the cross-checks and searches shared
  # between (simulated) processes (tests/CMakeLists.txt builds only their files under TSan).
  clang_build "$dir" thread -- coordkit_tests
  ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" -R "^(ThreadSafety|Multistart|CrossChecks|ProcessGroup)\."
else
  dir=${COORDKIT_SANITIZE_DIR:-build-asan}
  clang_build "$dir" "$kind" --
  # Left to the Release run (scripts/test.sh), so that the four CI stages stay under 25
  # minutes: two regressions (under ASan hs071's and three_robots' analyses with cross-checks
  # took 147 s and 117 s), hs071's solve --check (61 s) and the drones' and the doorway's
  # 20-start analyses (52 s, 58 s). What they run (Ipopt checks, constrained classification,
  # robot models) other tests here run too.
  ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" \
    -E "^(regression\.(mcp\.hs071|robots\.three_robots)\.|cli\.solve_check\.mcp\.hs071|RobotTeams\.(FourDronesConverge|DoorwayUnicyclesConverge))"
fi
