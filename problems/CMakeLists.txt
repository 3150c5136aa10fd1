add_library(coordkit_problems
  src/expr.cpp
  src/builder.cpp
  src/parse.cpp
  src/graph.cpp
  src/tape.cpp
  src/input_error.cpp
  src/game.cpp
  src/sparse_pattern.cpp
  src/compile.cpp
  src/compiled_game.cpp
  src/loader.cpp
  src/mcp_model.cpp
  src/vector_expansion.cpp
  src/dynamics_library.cpp
  src/geometry.cpp
  src/cost_terms.cpp)
add_library(coordkit::problems ALIAS coordkit_problems)
set_target_properties(coordkit_problems PROPERTIES EXPORT_NAME problems)
target_include_directories(coordkit_problems PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(coordkit_problems PUBLIC Eigen3::Eigen PRIVATE yaml-cpp $<BUILD_INTERFACE:coordkit_warnings>)
# The tape's interpreter is multiversioned (AVX-512, AVX2, baseline): no FMA contraction, so that
# every clone rounds alike, and no precompiled header (which carries other options).
set_source_files_properties(src/tape.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off
  SKIP_PRECOMPILE_HEADERS ON)
coordkit_precompile_headers(coordkit_problems <Eigen/Dense> <Eigen/SparseCore> <string> <vector> <algorithm> <cmath>)
