add_library(coordkit_interval src/interval.cpp src/coordination.cpp src/analysis.cpp src/checks.cpp src/settings.cpp
  src/coordinated_equilibria.cpp src/nominal.cpp src/price_of_communication.cpp
  src/miscoordination.cpp src/family_coordination.cpp)
add_library(coordkit::interval ALIAS coordkit_interval)
set_target_properties(coordkit_interval PROPERTIES EXPORT_NAME interval)
target_include_directories(coordkit_interval PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(coordkit_interval PUBLIC coordkit_classify PRIVATE $<BUILD_INTERFACE:coordkit_warnings>)
coordkit_precompile_headers(coordkit_interval <Eigen/Dense> <Eigen/SparseCore> <string> <vector> <algorithm> <cmath>)
