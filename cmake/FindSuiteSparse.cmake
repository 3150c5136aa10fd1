# Find module for SuiteSparse 5.x (Debian 12 ships neither CMake nor pkg-config files).
# Components: KLU AMD COLAMD BTF CHOLMOD UMFPACK CONFIG. Each found component gives the
# imported target SuiteSparse::<component> (lower-case library name on disk).
include(FindPackageHandleStandardArgs)

find_path(SuiteSparse_INCLUDE_DIR NAMES SuiteSparse_config.h PATH_SUFFIXES suitesparse)

set(_ss_all CONFIG KLU AMD COLAMD BTF CHOLMOD UMFPACK CAMD CCOLAMD)
if(NOT SuiteSparse_FIND_COMPONENTS)
  set(SuiteSparse_FIND_COMPONENTS KLU AMD COLAMD BTF CONFIG)
endif()
# KLU needs its ordering libraries and the config library at link time.
list(APPEND SuiteSparse_FIND_COMPONENTS CONFIG)
list(REMOVE_DUPLICATES SuiteSparse_FIND_COMPONENTS)

foreach(_c IN LISTS SuiteSparse_FIND_COMPONENTS)
  if(_c STREQUAL "CONFIG")
    set(_lib suitesparseconfig)
  else()
    string(TOLOWER ${_c} _lib)
  endif()
  find_library(SuiteSparse_${_c}_LIBRARY NAMES ${_lib})
  if(SuiteSparse_${_c}_LIBRARY AND SuiteSparse_INCLUDE_DIR)
    set(SuiteSparse_${_c}_FOUND TRUE)
    if(NOT TARGET SuiteSparse::${_c})
      add_library(SuiteSparse::${_c} UNKNOWN IMPORTED)
      set_target_properties(SuiteSparse::${_c} PROPERTIES
        IMPORTED_LOCATION "${SuiteSparse_${_c}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparse_INCLUDE_DIR}")
    endif()
  else()
    set(SuiteSparse_${_c}_FOUND FALSE)
  endif()
  mark_as_advanced(SuiteSparse_${_c}_LIBRARY)
endforeach()

foreach(_c KLU CHOLMOD UMFPACK)
  if(TARGET SuiteSparse::${_c})
    set(_deps SuiteSparse::CONFIG)
    foreach(_d AMD COLAMD BTF CAMD CCOLAMD)
      if(TARGET SuiteSparse::${_d})
        list(APPEND _deps SuiteSparse::${_d})
      endif()
    endforeach()
    set_property(TARGET SuiteSparse::${_c} APPEND PROPERTY INTERFACE_LINK_LIBRARIES ${_deps})
  endif()
endforeach()

find_package_handle_standard_args(SuiteSparse
  REQUIRED_VARS SuiteSparse_INCLUDE_DIR
  HANDLE_COMPONENTS)
mark_as_advanced(SuiteSparse_INCLUDE_DIR)
