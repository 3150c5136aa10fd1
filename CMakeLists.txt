cmake_minimum_required(VERSION 3.22)
project(coordkit VERSION 0.1.0 DESCRIPTION "When should a team of agents coordinate?" LANGUAGES CXX)

option(COORDKIT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(COORDKIT_BUILD_BENCH "Build the benchmarks in bench/" OFF)
option(COORDKIT_BUILD_APP "Build the coordkit command line" ON)
# A sanitizer build, e.g. -DCOORDKIT_SANITIZE=address,undefined (scripts/sanitize.sh) or thread.
set(COORDKIT_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread")
# libFuzzer targets in tests/fuzz (clang; scripts/fuzz.sh): every library instrumented.
option(COORDKIT_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(COORDKIT_BUILD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(COORDKIT_SANITIZE)
  add_compile_options(-fsanitize=${COORDKIT_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  # Recoverable, so that tests/sanitizers/ubsan.supp can name Eigen's null + offset for blocks of
  # empty matrices; any other report still halts (UBSAN_OPTIONS=halt_on_error=1).
  if(COORDKIT_SANITIZE MATCHES "undefined" AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_compile_options(-fsanitize-recover=pointer-overflow)
  endif()
  add_link_options(-fsanitize=${COORDKIT_SANITIZE})
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(cmake/CoordkitDependencies.cmake)
include(cmake/CoordkitReportSchema.cmake)
include(cmake/CoordkitPrecompiledHeaders.cmake)
include(GNUInstallDirs)

# Warnings are errors in no one's build but are kept at zero (see README).
add_library(coordkit_warnings INTERFACE)
# -Wno-restrict: GCC 12 reports a false positive (GCC bug 105329) inside libstdc++ string
# concatenation at -O2 and above.
target_compile_options(coordkit_warnings INTERFACE -Wall -Wextra -Wpedantic
                                                   $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
# With precompiled headers GCC 12 loses the system-header status of libstdc++'s string code and
# reports that family's false positives from it (std::string operator+, push_back of a literal);
# without them (-DCOORDKIT_PRECOMPILED_HEADERS=OFF) these warnings stay on.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND COORDKIT_PRECOMPILED_HEADERS)
  target_compile_options(coordkit_warnings INTERFACE -Wno-stringop-overflow -Wno-stringop-overread
                                                     -Wno-array-bounds)
endif()

add_subdirectory(problems)
add_subdirectory(solvers)
add_subdirectory(classify)
add_subdirectory(interval)

add_library(coordkit INTERFACE)
add_library(coordkit::coordkit ALIAS coordkit)
target_link_libraries(coordkit INTERFACE coordkit_problems coordkit_solvers coordkit_classify
                                         coordkit_interval)

if(COORDKIT_BUILD_APP)
  add_subdirectory(app)
endif()
if(COORDKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COORDKIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(COORDKIT_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(cmake/CoordkitInstall.cmake)
