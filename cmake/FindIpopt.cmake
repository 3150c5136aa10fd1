# Find module for Ipopt: Debian's coinor-libipopt-dev ships only a pkg-config file (ipopt.pc).
# Gives the imported target Ipopt::Ipopt.
include(FindPackageHandleStandardArgs)
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(PC_IPOPT QUIET IMPORTED_TARGET GLOBAL ipopt)
endif()
if(PC_IPOPT_FOUND AND NOT TARGET Ipopt::Ipopt)
  add_library(Ipopt::Ipopt INTERFACE IMPORTED)
  target_link_libraries(Ipopt::Ipopt INTERFACE PkgConfig::PC_IPOPT)
endif()
find_package_handle_standard_args(Ipopt REQUIRED_VARS PC_IPOPT_FOUND VERSION_VAR PC_IPOPT_VERSION)
