#!/usr/bin/env bash
# Installs coordkit's dependencies on Debian 12 (only the missing packages; quick when all are
# there) and builds Release into ${COORDKIT_BUILD_DIR:-build}. Idempotent.
#   COORDKIT_CMAKE_ARGS  extra arguments for the CMake configure step
#   scripts/setup.sh --deps-only   installs the packages only
#   scripts/setup.sh --with-clang --deps-only   also clang (sanitizer and fuzzing builds)
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libsuitesparse-dev libnlopt-dev libnlopt-cxx-dev coinor-libipopt-dev
  libboost-dev libboost-program-options-dev
  googletest libgtest-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev gnuplot-nox
  python3-dev python3-pybind11 python3-numpy python3-scipy python3-matplotlib python3-pytest
  libopenmpi-dev openmpi-bin
)

# --with-clang: also clang and its runtime (libFuzzer, the sanitizers), for scripts/sanitize.sh
# and scripts/fuzz.sh.
if [ "${1:-}" = "--with-clang" ]; then PACKAGES+=(clang libclang-rt-14-dev); shift; fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# --deps-only: the packages, no build (scripts/fuzz.sh builds with clang itself).
if [ "${1:-}" = "--deps-only" ]; then exit 0; fi

BUILD_DIR=${COORDKIT_BUILD_DIR:-build}
# shellcheck disable=SC2086
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release ${COORDKIT_CMAKE_ARGS:-} >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)"
