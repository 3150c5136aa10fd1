# libFuzzer targets (clang only; scripts/fuzz.sh configures a clang build with
# -DCOORDKIT_BUILD_FUZZ=ON, which instruments every library for coverage and ASan).
foreach(target fuzz_expression fuzz_problem_file)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE coordkit_problems)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
