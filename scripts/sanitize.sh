#!/usr/bin/env bash
# The test suite under sanitizers: ASan + UBSan (default) or TSan, in their own build directory.
# Any report fails the test that triggered it (-fno-sanitize-recover).
#   scripts/sanitize.sh                 address,undefined into build-asan
#   scripts/sanitize.sh thread          thread into build-tsan (the multithreaded tests only)
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-address,undefined}
scripts/setup.sh --deps-only >/dev/null
if [ "$kind" = thread ]; then
  dir=${COORDKIT_SANITIZE_DIR:-build-tsan}
  filter=(-R "Threads|Multistart|Parallel|AnyThreadCount|CrossCheck")
else
  dir=${COORDKIT_SANITIZE_DIR:-build-asan}
  filter=()
fi
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCOORDKIT_SANITIZE="$kind" >/dev/null
cmake --build "$dir" -j "$(nproc)"
# Leaks inside the Fortran and MUMPS runtimes that Ipopt loads are theirs, not ours.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1}
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" "${filter[@]}"
