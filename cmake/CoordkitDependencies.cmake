# Every dependency comes from a Debian 12 package. A missing one stops CMake with the name of the
# package to install (scripts/setup.sh installs them all).
macro(coordkit_require found debian_package what)
  if(NOT ${found})
    message(FATAL_ERROR
      "coordkit: ${what} not found. Install the Debian package: apt-get install ${debian_package}"
      "  (or run scripts/setup.sh, which installs every dependency)")
  endif()
endmacro()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_LIST_DIR}")

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 CONFIG QUIET)
coordkit_require(Eigen3_FOUND libeigen3-dev "Eigen 3")

find_package(SuiteSparse QUIET COMPONENTS KLU AMD COLAMD BTF CHOLMOD)
coordkit_require(SuiteSparse_FOUND libsuitesparse-dev "SuiteSparse (KLU, CHOLMOD)")

find_package(Ipopt QUIET)
coordkit_require(Ipopt_FOUND coinor-libipopt-dev "Ipopt (pkg-config module 'ipopt')")

# Debian ships two CMake configs both named NLopt (nlopt and nlopt_cxx); pin the C one, which
# defines NLopt::nlopt.
find_package(NLopt CONFIG QUIET NO_DEFAULT_PATH
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt ${CMAKE_PREFIX_PATH})
if(NOT TARGET NLopt::nlopt)
  set(NLopt_FOUND FALSE)
endif()
coordkit_require(NLopt_FOUND "libnlopt-dev libnlopt-cxx-dev" "NLopt (CMake target NLopt::nlopt)")

find_package(Boost 1.74 QUIET COMPONENTS program_options)
coordkit_require(Boost_FOUND "libboost-dev libboost-program-options-dev" "Boost (program_options)")

find_package(yaml-cpp CONFIG QUIET)
coordkit_require(yaml-cpp_FOUND libyaml-cpp-dev "yaml-cpp")

find_package(nlohmann_json 3 CONFIG QUIET)
coordkit_require(nlohmann_json_FOUND nlohmann-json3-dev "nlohmann-json")

if(COORDKIT_BUILD_TESTS)
  find_package(GTest CONFIG QUIET)
  coordkit_require(GTest_FOUND "googletest libgtest-dev" "GoogleTest")
endif()
if(COORDKIT_BUILD_BENCH)
  find_package(benchmark CONFIG QUIET)
  coordkit_require(benchmark_FOUND libbenchmark-dev "Google Benchmark")
endif()
