include(GoogleTest)

# Under TSan (scripts/sanitize.sh thread) only the multithreaded tests are built and run: the
# pool, the multistart, threaded classification and the cross-checks (a TSan build of all of
# them would not fit CI's time).
if(COORDKIT_SANITIZE STREQUAL "thread")
  set(test_sources test_threads.cpp test_analysis.cpp test_cross_checks.cpp test_process_group.cpp)
else()
  set(test_sources
    test_parse.cpp test_graph.cpp test_loader.cpp test_derivatives.cpp test_closed_forms.cpp
    test_threads.cpp test_builder.cpp test_modules.cpp test_cli.cpp test_mcp.cpp test_analysis.cpp
    test_cone.cpp test_coordination.cpp test_cross_checks.cpp test_consistency.cpp
    test_deflation.cpp test_standard_problems.cpp test_mcp_files.cpp test_verdicts.cpp
    test_symmetry.cpp test_settings.cpp test_hostile_inputs.cpp test_staged_intervals.cpp
    test_smoothing.cpp test_json_schema.cpp test_infeasibility.cpp test_robot_language.cpp
    test_process_group.cpp test_sweep.cpp test_beyond_the_paper.cpp)
endif()
add_executable(coordkit_tests ${test_sources})
target_include_directories(coordkit_tests PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(coordkit_tests PRIVATE coordkit::coordkit GTest::gtest_main
                                             nlohmann_json::nlohmann_json Ipopt::Ipopt coordkit_warnings)
coordkit_precompile_headers(coordkit_tests <gtest/gtest.h> <Eigen/Dense> <Eigen/SparseCore> <nlohmann/json.hpp> <string> <vector> <algorithm> <cmath>)
target_compile_definitions(coordkit_tests PRIVATE
  COORDKIT_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  COORDKIT_TEST_INPUTS="${CMAKE_CURRENT_SOURCE_DIR}/inputs"
  COORDKIT_REPORT_SCHEMA="${PROJECT_SOURCE_DIR}/docs/report.schema.json"
  COORDKIT_CLI="$<TARGET_FILE:coordkit_cli>")
if(NOT COORDKIT_SANITIZE STREQUAL "thread")
  add_dependencies(coordkit_tests coordkit_cli)
  target_link_libraries(coordkit_tests PRIVATE coordkit_report)
endif()
gtest_discover_tests(coordkit_tests DISCOVERY_TIMEOUT 60)

# The Python module's tests (pytest), against the CLI and the data/ files.
if(TARGET _coordkit)
  add_test(NAME python.pytest
           COMMAND ${COORDKIT_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;COORDKIT_CLI=$<TARGET_FILE:coordkit_cli>;COORDKIT_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg"
    TIMEOUT 900)
  add_test(NAME example.python_paper
           COMMAND ${COORDKIT_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/paper.py
                   ${CMAKE_CURRENT_BINARY_DIR}/python-paper)
  set_tests_properties(example.python_paper PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MPLBACKEND=Agg"
    PASS_REGULAR_EXPRESSION "dynamic_T6: [0-9]+ solutions .*most mass p\\* = 0\\.1444 on stages \\[4, 5\\].*dynamic_T6_p_heatmap.png")
endif()

# mpirun -np 1, 2, 3: the same reports (tests/mpi/same_reports.py). Not in sanitizer builds (the
# MPI library is not instrumented).
if(COORDKIT_MPIEXEC AND COORDKIT_PYTHON_EXECUTABLE AND NOT COORDKIT_SANITIZE)
  set(data ${PROJECT_SOURCE_DIR}/data)
  set(mpi_cases
      "analyze_T10|analyze|${data}/paper/dynamic_T10.yaml|--starts|2000|--search|both|--deflation-starts|16|--threads|1"
      "analyze_three_robots|analyze|${data}/robots/three_robots.yaml|--threads|2"
      "until_stable_T6|analyze|${data}/paper/dynamic_T6.yaml|--starts|100|--until-stable|--threads|1"
      "solve_mcp|solve|${data}/mcp/mathiesen.yaml|--starts|50|--deflation-starts|3"
      "solve_game|solve|${data}/robots/swap_2d.yaml|--starts|6"
      "coordinated_T6|analyze|${data}/paper/dynamic_T6.yaml|--starts|300|--coordinated-equilibria|--search|both|--deflation-starts|2|--threads|1"
      "coalitions_bystander|analyze|${data}/beyond/bystander.yaml|--search|both|--deflation-starts|2|--threads|1"
      "sweep_T6|sweep|${data}/paper/dynamic_T6.yaml|--param|tau=0.45:0.55:4|--starts|500|--continuation|--no-plots")
  foreach(case IN LISTS mpi_cases)
    string(REPLACE "|" ";" words "${case}")
    list(POP_FRONT words name)
    add_test(NAME mpi.${name}
             COMMAND ${COORDKIT_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/same_reports.py
                     ${COORDKIT_MPIEXEC} $<TARGET_FILE:coordkit_cli> ${words})
    # CI runs as root; Open MPI refuses that unless told.
    set_tests_properties(mpi.${name} PROPERTIES
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
      TIMEOUT 600 RUN_SERIAL TRUE)
  endforeach()
endif()

# The README's builder example, compiled and run.
add_executable(example_dynamic_separation ${PROJECT_SOURCE_DIR}/examples/dynamic_separation.cpp)
target_link_libraries(example_dynamic_separation PRIVATE coordkit::coordkit coordkit_warnings)
add_test(NAME example.dynamic_separation COMMAND example_dynamic_separation)
set_tests_properties(example.dynamic_separation PROPERTIES PASS_REGULAR_EXPRESSION "12 variables, f = ")

# The main job's command over every paper problem.
add_test(NAME cli.check_paper_data COMMAND coordkit_cli check ${PROJECT_SOURCE_DIR}/data/paper/static.yaml
         ${PROJECT_SOURCE_DIR}/data/paper/dynamic_T6.yaml ${PROJECT_SOURCE_DIR}/data/paper/dynamic_T10.yaml
         ${PROJECT_SOURCE_DIR}/data/paper/remark_quadratic.yaml ${PROJECT_SOURCE_DIR}/data/robots/swap_2d.yaml)

# Beyond the paper from the command line: the closed forms of data/beyond (the unit tests derive
# them) reach the summary and the figures.
add_test(NAME cli.beyond_two_stage
         COMMAND coordkit_cli analyze ${PROJECT_SOURCE_DIR}/data/beyond/two_stage_general_sum.yaml
                 --plots --out ${CMAKE_CURRENT_BINARY_DIR}/beyond-two-stage)
set_tests_properties(cli.beyond_two_stage PROPERTIES PASS_REGULAR_EXPRESSION
                     "p = 0.3459  \\[1, 2\\]  \\|SOL_S\\| = 1  fbar = 1.384615")
add_test(NAME cli.beyond_bystander
         COMMAND coordkit_cli analyze ${PROJECT_SOURCE_DIR}/data/beyond/bystander.yaml --plots
                 --out ${CMAKE_CURRENT_BINARY_DIR}/beyond-bystander)
set_tests_properties(cli.beyond_bystander PROPERTIES PASS_REGULAR_EXPRESSION
                     "a\\+b +p = 0.2552  q = 0.2500.*a\\+c +p = 0.2457")

# find_package(coordkit) against the installed tree, from a separate project (not in a sanitizer
# build: the consumer links without the sanitizer runtime).
if(NOT COORDKIT_SANITIZE)
  add_test(NAME install.consumer_project
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
  set_tests_properties(install.consumer_project PROPERTIES TIMEOUT 600)
endif()

# Regression over data/: a fresh analysis of every problem file with its independent cross-checks
# (analyze --checks exits 3 when one fails), re-verified from the report
# (coordkit verify) and compared with the expected outcome stored beside the file.
foreach(problem paper/static paper/remark_quadratic paper/dynamic_T6 paper/dynamic_T10 robots/swap_2d
                mcp/kojima_shindo mcp/josephy mcp/box_lcp mcp/hs071 gnep/harker gnep/river_basin
                gnep/nash_cournot gnep/nash_cournot_max robots/three_robots robots/intersection
                robots/merge_general_sum robots/highway_merge)
  string(REPLACE "/" "." name ${problem})
  set(report_dir ${CMAKE_CURRENT_BINARY_DIR}/regression/${name})
  add_test(NAME regression.${name}.analyze
           COMMAND coordkit_cli analyze ${PROJECT_SOURCE_DIR}/data/${problem}.yaml --quiet --checks --out ${report_dir})
  set_tests_properties(regression.${name}.analyze PROPERTIES FIXTURES_SETUP ${name})
  add_test(NAME regression.${name}.verify COMMAND coordkit_cli verify ${report_dir}/report.json)
  add_test(NAME regression.${name}.expected
           COMMAND coordkit_cli regress ${report_dir}/report.json ${PROJECT_SOURCE_DIR}/data/${problem}.expected.json)
  set_tests_properties(regression.${name}.verify regression.${name}.expected PROPERTIES FIXTURES_REQUIRED ${name})
endforeach()

# A kind: mcp problem file through `coordkit solve`.
add_test(NAME cli.solve_kojima_shindo_mcp
         COMMAND coordkit_cli solve ${PROJECT_SOURCE_DIR}/data/mcp/kojima_shindo_mcp.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/solve-ks)
set_tests_properties(cli.solve_kojima_shindo_mcp PROPERTIES PASS_REGULAR_EXPRESSION "2 distinct solutions")

# Every standard problem (every file of data/mcp and data/gnep) through `coordkit solve --check`:
# each of its standard starts solves and every known solution the file lists is found (exit 3
# otherwise).
file(GLOB standard_problems RELATIVE ${PROJECT_SOURCE_DIR}/data ${PROJECT_SOURCE_DIR}/data/mcp/*.yaml
     ${PROJECT_SOURCE_DIR}/data/gnep/*.yaml)
foreach(file ${standard_problems})
  string(REGEX REPLACE "\\.yaml$" "" problem ${file})
  string(REPLACE "/" "." name ${problem})
  add_test(NAME cli.solve_check.${name}
           COMMAND coordkit_cli solve ${PROJECT_SOURCE_DIR}/data/${problem}.yaml --check --quiet
                   --out ${CMAKE_CURRENT_BINARY_DIR}/solve-check/${name})
endforeach()
# A known solution that is not one: --check fails (exit 3), naming the reason.
add_test(NAME cli.solve_check_fails_on_a_wrong_known_solution
         COMMAND coordkit_cli solve ${CMAKE_CURRENT_SOURCE_DIR}/inputs/wrong_known_solution.yaml --check
                 --out ${CMAKE_CURRENT_BINARY_DIR}/solve-wrong)
set_tests_properties(cli.solve_check_fails_on_a_wrong_known_solution PROPERTIES
                     PASS_REGULAR_EXPRESSION "known solution 1: NOT found.*check failed")
# A start naming a variable the problem does not have: file, line and column of the name.
add_test(NAME cli.solve_unknown_start_variable
         COMMAND coordkit_cli solve ${CMAKE_CURRENT_SOURCE_DIR}/inputs/unknown_start_variable.yaml
                 --out ${CMAKE_CURRENT_BINARY_DIR}/solve-unknown)
set_tests_properties(cli.solve_unknown_start_variable PROPERTIES
                     PASS_REGULAR_EXPRESSION "unknown_start_variable.yaml:6:18: .*unknown variable 'p3.x'")
