coordkit_report_schema_source(report_schema_source)

add_executable(coordkit_cli main.cpp cli.cpp check_command.cpp eval_command.cpp point_file.cpp analyze_command.cpp report.cpp plot_command.cpp
                           figures.cpp interrupt_guard.cpp report_reader.cpp verify_command.cpp regress_command.cpp solve_command.cpp
                           settings_options.cpp start_option.cpp json_schema.cpp export_command.cpp robot_report.cpp
                           ${report_schema_source})
target_include_directories(coordkit_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(coordkit_cli PRIVATE COORDKIT_VERSION="${PROJECT_VERSION}")
set_target_properties(coordkit_cli PROPERTIES OUTPUT_NAME coordkit)
target_link_libraries(coordkit_cli PRIVATE coordkit::coordkit Boost::program_options
                                           nlohmann_json::nlohmann_json coordkit_warnings)
coordkit_precompile_headers(coordkit_cli <Eigen/Dense> <Eigen/SparseCore> <nlohmann/json.hpp> <string> <vector> <algorithm> <cmath>)
install(TARGETS coordkit_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
