# libFuzzer targets (clang only; scripts/fuzz.sh configures a clang build with
# -DCOORDKIT_BUILD_FUZZ=ON, which instruments every library for coverage and ASan).
foreach(target fuzz_expression fuzz_problem_file)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE coordkit_problems)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# The report readers of the command line (app/), with the schema compiled in as there.
set(app_dir ${PROJECT_SOURCE_DIR}/app)
coordkit_report_schema_source(report_schema_source)
add_executable(fuzz_report fuzz_report.cpp ${app_dir}/report_reader.cpp ${app_dir}/json_schema.cpp
                           ${app_dir}/figures.cpp ${app_dir}/beyond_figures.cpp ${app_dir}/interrupt_guard.cpp ${app_dir}/cli.cpp
                           ${report_schema_source})
target_include_directories(fuzz_report PRIVATE ${app_dir})
target_link_libraries(fuzz_report PRIVATE coordkit::coordkit Boost::program_options
                                          nlohmann_json::nlohmann_json)
target_compile_options(fuzz_report PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_report PRIVATE -fsanitize=fuzzer)
