add_library(coordkit_classify src/cone.cpp src/definiteness.cpp src/null_space.cpp src/second_order.cpp src/critical_cone.cpp
                              src/team_kkt.cpp src/classification.cpp src/potential.cpp
                              src/spectral_radius.cpp src/staged_intervals.cpp src/symmetric_matrices.cpp
                              src/lagrangian_cones.cpp src/partial_equilibrium.cpp)
add_library(coordkit::classify ALIAS coordkit_classify)
set_target_properties(coordkit_classify PROPERTIES EXPORT_NAME classify)
target_include_directories(coordkit_classify PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(coordkit_classify PUBLIC coordkit_solvers Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:coordkit_warnings>)
coordkit_precompile_headers(coordkit_classify <Eigen/Dense> <Eigen/SparseCore> <string> <vector> <algorithm> <cmath>)
