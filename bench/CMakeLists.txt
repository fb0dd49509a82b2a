# armplan::bench: the benchmark runner and its aggregates (armplan bench).
# With MPI (ARMPLAN_WITH_MPI, top-level CMakeLists.txt), `mpirun -n N
# armplan bench` shares the runs over the ranks (bench/mpi.cpp); without, a
# bench started under mpirun says so and stops (bench/no_mpi.cpp).
if(ARMPLAN_WITH_MPI)
  set(ARMPLAN_MPI_SOURCE mpi.cpp)
else()
  set(ARMPLAN_MPI_SOURCE no_mpi.cpp)
endif()

add_library(armplan_bench records.cpp aggregate.cpp stats.cpp writers.cpp tables.cpp runner.cpp
  references.cpp ioh.cpp ${ARMPLAN_MPI_SOURCE})
add_library(armplan::bench ALIAS armplan_bench)
target_link_libraries(armplan_bench PUBLIC armplan::problem nlohmann_json::nlohmann_json
  PRIVATE armplan::problem_io armplan::solvers Threads::Threads)
if(ARMPLAN_WITH_MPI)
  target_link_libraries(armplan_bench PRIVATE MPI::MPI_CXX)
endif()

if(ARMPLAN_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(micro)
  endif()
endif()
