# install() rules and the exported package: find_package(coordkit) gives coordkit::coordkit.
include(CMakePackageConfigHelpers)
set(COORDKIT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/coordkit)
set_target_properties(coordkit PROPERTIES EXPORT_NAME coordkit)

install(TARGETS coordkit coordkit_problems coordkit_solvers coordkit_classify coordkit_interval
  EXPORT coordkitTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(module problems solvers classify interval)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(EXPORT coordkitTargets NAMESPACE coordkit:: DESTINATION ${COORDKIT_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/coordkitConfig.cmake.in
  ${PROJECT_BINARY_DIR}/coordkitConfig.cmake INSTALL_DESTINATION ${COORDKIT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/coordkitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/coordkitConfig.cmake
              ${PROJECT_BINARY_DIR}/coordkitConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindSuiteSparse.cmake
  DESTINATION ${COORDKIT_CMAKE_DIR})
