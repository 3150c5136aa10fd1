# The report schema is compiled in, so that the readers need no file at run time.
set(report_schema_file ${PROJECT_SOURCE_DIR}/docs/report.schema.json)
file(READ ${report_schema_file} REPORT_SCHEMA)
configure_file(report_schema.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/report_schema.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${report_schema_file})

add_executable(coordkit_cli main.cpp cli.cpp check_command.cpp eval_command.cpp point_file.cpp analyze_command.cpp report.cpp plot_command.cpp
                           figures.cpp interrupt_guard.cpp report_reader.cpp verify_command.cpp regress_command.cpp solve_command.cpp
                           settings_options.cpp start_option.cpp json_schema.cpp
                           ${CMAKE_CURRENT_BINARY_DIR}/report_schema.cpp)
target_include_directories(coordkit_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(coordkit_cli PROPERTIES OUTPUT_NAME coordkit)
target_link_libraries(coordkit_cli PRIVATE coordkit::coordkit Boost::program_options
                                           nlohmann_json::nlohmann_json coordkit_warnings)
install(TARGETS coordkit_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
