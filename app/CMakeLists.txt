coordkit_report_schema_source(report_schema_source)

# The report and the settings' command-line and JSON forms: the CLI's and the Python module's.
add_library(coordkit_report STATIC report.cpp robot_report.cpp settings_options.cpp cli.cpp
                                   solve_report.cpp start_option.cpp report_reader.cpp
                                   verify_report.cpp json_schema.cpp sweep.cpp equilibria_report.cpp price_report.cpp
                                   miscoordination_report.cpp
                                   ${report_schema_source})
target_include_directories(coordkit_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(coordkit_report PUBLIC coordkit::coordkit Boost::program_options
                                             nlohmann_json::nlohmann_json PRIVATE coordkit_warnings)
coordkit_precompile_headers(coordkit_report <Eigen/Dense> <nlohmann/json.hpp> <string> <vector>)

add_executable(coordkit_cli main.cpp check_command.cpp eval_command.cpp point_file.cpp analyze_command.cpp plot_command.cpp
                           figures.cpp interrupt_guard.cpp verify_command.cpp regress_command.cpp solve_command.cpp
                           export_command.cpp mpi_process_group.cpp sweep_command.cpp
                           sweep_figures.cpp beyond_figures.cpp)
target_include_directories(coordkit_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(coordkit_cli PRIVATE COORDKIT_VERSION="${PROJECT_VERSION}")
set_target_properties(coordkit_cli PROPERTIES OUTPUT_NAME coordkit)
# MPI (Debian's Open MPI): `mpirun -np K coordkit analyze ...` shares the starts between K
# processes (app/mpi_process_group.hpp). Without it the CLI runs as one process.
# Not in sanitizer builds: the MPI library is not instrumented.
option(COORDKIT_WITH_MPI "Share searches between MPI processes" ON)
if(COORDKIT_SANITIZE OR COORDKIT_BUILD_FUZZ)
  set(COORDKIT_WITH_MPI OFF)
endif()
if(COORDKIT_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API, without the deprecated C++ bindings
  find_package(MPI COMPONENTS CXX)
endif()
if(COORDKIT_WITH_MPI AND MPI_CXX_FOUND)
  # The MPI calls in a module that the CLI opens only under a launcher (app/mpi_calls.hpp), next
  # to the executable in the build tree and in LIBDIR/coordkit when installed.
  add_library(coordkit_mpi MODULE mpi_module.cpp)
  target_link_libraries(coordkit_mpi PRIVATE MPI::MPI_CXX coordkit_warnings)
  set_target_properties(coordkit_mpi PROPERTIES CXX_VISIBILITY_PRESET hidden)
  install(TARGETS coordkit_mpi LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/coordkit)
  add_dependencies(coordkit_cli coordkit_mpi)
  target_link_libraries(coordkit_cli PRIVATE ${CMAKE_DL_LIBS})
  target_compile_definitions(coordkit_cli PRIVATE COORDKIT_WITH_MPI=1
    COORDKIT_MPI_MODULE_NAME="$<TARGET_FILE_NAME:coordkit_mpi>"
    COORDKIT_MPI_MODULE_INSTALLED="${CMAKE_INSTALL_FULL_LIBDIR}/coordkit/$<TARGET_FILE_NAME:coordkit_mpi>")
  set(COORDKIT_MPIEXEC ${MPIEXEC_EXECUTABLE} CACHE INTERNAL "the MPI launcher the tests use")
else()
  message(STATUS "coordkit: no MPI (scripts/setup.sh installs libopenmpi-dev); one process")
  target_compile_definitions(coordkit_cli PRIVATE COORDKIT_WITH_MPI=0)
  set(COORDKIT_MPIEXEC "" CACHE INTERNAL "the MPI launcher the tests use")
endif()
target_link_libraries(coordkit_cli PRIVATE coordkit_report coordkit::coordkit Boost::program_options
                                           nlohmann_json::nlohmann_json coordkit_warnings)
coordkit_precompile_headers(coordkit_cli <Eigen/Dense> <Eigen/SparseCore> <nlohmann/json.hpp> <string> <vector> <algorithm> <cmath>)
install(TARGETS coordkit_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The Python module (not in sanitizer or fuzzing builds: the interpreter is not instrumented).
option(COORDKIT_PYTHON "Build the Python module (pybind11)" ON)
if(COORDKIT_PYTHON AND NOT COORDKIT_SANITIZE AND NOT COORDKIT_BUILD_FUZZ)
  add_subdirectory(python)
endif()
