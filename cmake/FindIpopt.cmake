# Find module for Ipopt: Debian's coinor-libipopt-dev ships only a pkg-config file (ipopt.pc).
# coordkit opens Ipopt's C interface with dlopen at its first use (solvers/src/ipopt_c_api.hpp),
# so it needs the headers and the library's soname, not a link:
#   Ipopt::Headers  an interface target with the include directories and compile flags
#   IPOPT_SONAME    the name to dlopen ("libipopt.so.1")
# Ipopt::Ipopt (headers and the link) is there for programs that call Ipopt themselves.
include(FindPackageHandleStandardArgs)
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(PC_IPOPT QUIET IMPORTED_TARGET GLOBAL ipopt)
endif()
if(PC_IPOPT_FOUND)
  find_library(IPOPT_LIBRARY NAMES ipopt HINTS ${PC_IPOPT_LIBRARY_DIRS})
  if(IPOPT_LIBRARY)
    # libipopt.so -> libipopt.so.1.9.9: the soname is the name up to the first version number.
    get_filename_component(ipopt_real "${IPOPT_LIBRARY}" REALPATH)
    get_filename_component(ipopt_real "${ipopt_real}" NAME)
    string(REGEX MATCH "^lib[^.]+\\.so\\.[0-9]+" IPOPT_SONAME "${ipopt_real}")
  endif()
  if(NOT IPOPT_SONAME)
    set(IPOPT_SONAME "libipopt.so.1")
  endif()
  if(NOT TARGET Ipopt::Ipopt)
    add_library(Ipopt::Ipopt INTERFACE IMPORTED)
    target_link_libraries(Ipopt::Ipopt INTERFACE PkgConfig::PC_IPOPT)
    add_library(Ipopt::Headers INTERFACE IMPORTED)
    target_include_directories(Ipopt::Headers INTERFACE ${PC_IPOPT_INCLUDE_DIRS})
    target_compile_options(Ipopt::Headers INTERFACE ${PC_IPOPT_CFLAGS_OTHER})
  endif()
endif()
find_package_handle_standard_args(Ipopt REQUIRED_VARS PC_IPOPT_FOUND VERSION_VAR PC_IPOPT_VERSION)
