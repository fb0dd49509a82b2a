# armplan::bench: the benchmark runner and its aggregates (armplan bench).
add_library(armplan_bench records.cpp aggregate.cpp stats.cpp writers.cpp tables.cpp runner.cpp references.cpp ioh.cpp)
add_library(armplan::bench ALIAS armplan_bench)
target_link_libraries(armplan_bench PUBLIC armplan::problem nlohmann_json::nlohmann_json
  PRIVATE armplan::problem_io armplan::solvers Threads::Threads)

if(ARMPLAN_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(micro)
  endif()
endif()
