# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: configures and builds with clang under
# sanitizers, -O1 with line tables (fast enough to run the whole suite, readable stack traces).
#   clang_build DIR SANITIZERS [CMAKE_ARGS...] -- [TARGETS...]
# The ASan + UBSan build also holds the libFuzzer targets (every library instrumented for
# coverage), so that fuzzing needs no build of its own.
clang_build() {
  local dir=$1 kind=$2
  shift 2
  local args=()
  while (($#)) && [ "$1" != "--" ]; do args+=("$1"); shift; done
  (($#)) && shift
  local targets=()
  for t in "$@"; do targets+=(--target "$t"); done
  if [ "$kind" = "address,undefined" ]; then args+=(-DCOORDKIT_BUILD_FUZZ=ON); fi
  CC=clang CXX=clang++ cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DCOORDKIT_SANITIZE="$kind" \
    "${args[@]}" >/dev/null
  cmake --build "$dir" -j "$(nproc)" "${targets[@]}"
}

# Any report fails the run (-fno-sanitize-recover), except what tests/sanitizers/ubsan.supp
# names: Eigen's null + offset for blocks of empty matrices.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:suppressions=$PWD/tests/sanitizers/ubsan.supp}
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1}
