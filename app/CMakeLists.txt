coordkit_report_schema_source(report_schema_source)

# The report and the settings' command-line and JSON forms: the CLI's and the Python module's.
add_library(coordkit_report STATIC report.cpp robot_report.cpp settings_options.cpp cli.cpp
                                   solve_report.cpp start_option.cpp report_reader.cpp
                                   verify_report.cpp json_schema.cpp ${report_schema_source})
target_include_directories(coordkit_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(coordkit_report PUBLIC coordkit::coordkit Boost::program_options
                                             nlohmann_json::nlohmann_json PRIVATE coordkit_warnings)
coordkit_precompile_headers(coordkit_report <Eigen/Dense> <nlohmann/json.hpp> <string> <vector>)

add_executable(coordkit_cli main.cpp check_command.cpp eval_command.cpp point_file.cpp analyze_command.cpp plot_command.cpp
                           figures.cpp interrupt_guard.cpp verify_command.cpp regress_command.cpp solve_command.cpp
                           export_command.cpp)
target_include_directories(coordkit_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(coordkit_cli PRIVATE COORDKIT_VERSION="${PROJECT_VERSION}")
set_target_properties(coordkit_cli PROPERTIES OUTPUT_NAME coordkit)
target_link_libraries(coordkit_cli PRIVATE coordkit_report coordkit::coordkit Boost::program_options
                                           nlohmann_json::nlohmann_json coordkit_warnings)
coordkit_precompile_headers(coordkit_cli <Eigen/Dense> <Eigen/SparseCore> <nlohmann/json.hpp> <string> <vector> <algorithm> <cmath>)
install(TARGETS coordkit_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The Python module (not in sanitizer or fuzzing builds: the interpreter is not instrumented).
option(COORDKIT_PYTHON "Build the Python module (pybind11)" ON)
if(COORDKIT_PYTHON AND NOT COORDKIT_SANITIZE AND NOT COORDKIT_BUILD_FUZZ)
  add_subdirectory(python)
endif()
