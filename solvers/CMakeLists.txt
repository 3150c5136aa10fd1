add_library(coordkit_solvers src/linear_solver.cpp src/semismooth_newton.cpp src/proximal_perturbation.cpp src/problem_file.cpp src/interior_point_rescue.cpp src/solution_set.cpp src/game_mcp.cpp src/multistart.cpp src/cross_checks.cpp
  src/kkt_residuals.cpp src/model_mcp.cpp src/infeasibility.cpp src/result_codec.cpp src/checkpoint.cpp src/partial_game_mcp.cpp src/ipopt_c_api.cpp)
# The small dense LU runs in AVX-512, AVX2 and baseline clones that must round alike: no
# contraction into FMA (GCC contracts under the avx512f target otherwise).
# The precompiled header would bring its own options back, so this file goes without it.
set_source_files_properties(src/linear_solver.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off
  SKIP_PRECOMPILE_HEADERS ON)
add_library(coordkit::solvers ALIAS coordkit_solvers)
set_target_properties(coordkit_solvers PROPERTIES EXPORT_NAME solvers)
target_include_directories(coordkit_solvers PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(coordkit_solvers
  PUBLIC coordkit_problems Eigen3::Eigen
  PRIVATE Threads::Threads SuiteSparse::KLU NLopt::nlopt ${CMAKE_DL_LIBS} $<BUILD_INTERFACE:coordkit_warnings>)
# Ipopt is opened with dlopen when first used (src/ipopt_c_api.hpp): its headers, not its library.
# Not a linked target: the exported static library must not ask consumers for Ipopt.
target_include_directories(coordkit_solvers PRIVATE $<TARGET_PROPERTY:Ipopt::Headers,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_options(coordkit_solvers PRIVATE $<TARGET_PROPERTY:Ipopt::Headers,INTERFACE_COMPILE_OPTIONS>)
set_source_files_properties(src/ipopt_c_api.cpp PROPERTIES COMPILE_DEFINITIONS COORDKIT_IPOPT_SONAME="${IPOPT_SONAME}")
coordkit_precompile_headers(coordkit_solvers <Eigen/Dense> <Eigen/SparseCore> <string> <vector> <algorithm> <cmath>)
