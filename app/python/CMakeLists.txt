# The Python module `coordkit` (pybind11, Debian's python3-pybind11): importable from
# ${PROJECT_BINARY_DIR}/python, installed into the interpreter's site-packages.
# Debian's interpreter: the one python3-numpy and the rest are installed for (a python3 earlier
# on PATH, say pyenv's, has none of them).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python_FOUND)
  message(STATUS "coordkit: pybind11 or the Python headers not found, no Python module "
                 "(scripts/setup.sh installs python3-pybind11 and python3-dev)")
  return()
endif()

set(package_dir ${PROJECT_BINARY_DIR}/python/coordkit)
# NO_EXTRAS: no link-time optimisation (a serial LTO link of the whole core, and its warning)
pybind11_add_module(_coordkit NO_EXTRAS module.cpp)
target_link_libraries(_coordkit PRIVATE coordkit_report coordkit::coordkit coordkit_warnings)
set_target_properties(_coordkit PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
foreach(file __init__.py plot.py)
  configure_file(coordkit/${file} ${package_dir}/${file} COPYONLY)
endforeach()

# Relative to the install prefix: /usr/local/lib/python3.11/dist-packages is on Debian's path.
execute_process(COMMAND ${Python_EXECUTABLE} -c
                        "import sys; print(f'lib/python{sys.version_info[0]}.{sys.version_info[1]}/dist-packages')"
                OUTPUT_VARIABLE site_packages OUTPUT_STRIP_TRAILING_WHITESPACE)
set(COORDKIT_PYTHON_INSTALL_DIR ${site_packages} CACHE STRING
    "where cmake --install puts the coordkit package, relative to the prefix")
install(TARGETS _coordkit LIBRARY DESTINATION ${COORDKIT_PYTHON_INSTALL_DIR}/coordkit)
install(FILES coordkit/__init__.py coordkit/plot.py
        DESTINATION ${COORDKIT_PYTHON_INSTALL_DIR}/coordkit)

# tests/CMakeLists.txt runs tests/python with it (python.pytest).
set(COORDKIT_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "the module's interpreter")
