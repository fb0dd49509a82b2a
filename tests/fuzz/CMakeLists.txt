# Fuzz targets of the readers (tests/fuzz/README.md). Each target is
# built twice: as a replay program (every build with tests: ctest gives it the
# seeds and every input a fuzzer found, once each) and, with
# ARMPLAN_BUILD_FUZZERS=ON under clang, as a libFuzzer program (scripts/run.sh
# asan runs each for a bounded time).
set(ARMPLAN_FUZZ_TARGETS scenario solution runs bench_files)
set(ARMPLAN_FUZZ_LIBS_scenario armplan::io)
set(ARMPLAN_FUZZ_LIBS_solution armplan::solution)
set(ARMPLAN_FUZZ_LIBS_runs armplan::bench)
set(ARMPLAN_FUZZ_LIBS_bench_files armplan::bench)
# The inputs each replay runs: seeds, then what fuzzing found (regressions/).
set(ARMPLAN_FUZZ_INPUTS_scenario ${PROJECT_SOURCE_DIR}/scenarios ${PROJECT_SOURCE_DIR}/tests/bad-inputs
  ${CMAKE_CURRENT_SOURCE_DIR}/seeds/scenario)
set(ARMPLAN_FUZZ_INPUTS_solution ${CMAKE_CURRENT_SOURCE_DIR}/seeds/solution)
set(ARMPLAN_FUZZ_INPUTS_runs ${CMAKE_CURRENT_SOURCE_DIR}/seeds/runs)
set(ARMPLAN_FUZZ_INPUTS_bench_files ${CMAKE_CURRENT_SOURCE_DIR}/seeds/bench_files)

foreach(t IN LISTS ARMPLAN_FUZZ_TARGETS)
  add_executable(${t}_replay replay_main.cpp ${t}_fuzz.cpp)
  target_include_directories(${t}_replay PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
  target_link_libraries(${t}_replay PRIVATE ${ARMPLAN_FUZZ_LIBS_${t}})
  set(inputs ${ARMPLAN_FUZZ_INPUTS_${t}})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
  endif()
  add_test(NAME FuzzReplay.${t} COMMAND ${t}_replay ${inputs})
  if(ARMPLAN_BUILD_FUZZERS)
    add_executable(${t}_fuzz ${t}_fuzz.cpp)
    target_include_directories(${t}_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
    target_link_libraries(${t}_fuzz PRIVATE ${ARMPLAN_FUZZ_LIBS_${t}})
    target_link_options(${t}_fuzz PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
