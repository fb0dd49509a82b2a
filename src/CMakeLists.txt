# One static library per folder, each with a namespaced alias (armplan::<folder>).
# A library's public headers are include/armplan/<folder>/; its internal ones
# sit beside its sources here and are never installed. docs/architecture.md
# says what each folder may include.
#
# armplan_library(NAME SOURCES...): the library armplan_NAME (alias
# armplan::NAME) with include/ as its public include path (relocatable once
# installed) and src/ as its private one.
function(armplan_library name)
  add_library(armplan_${name} ${ARGN})
  add_library(armplan::${name} ALIAS armplan_${name})
  target_include_directories(armplan_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_features(armplan_${name} PUBLIC cxx_std_20)
endfunction()

# Ceres' header-only Jet (ceres/jet.h) is the autodiff scalar of the arm
# model and the trajectory problem: its headers, privately, not its library
# (only solvers/ceres links Ceres); no public header includes it.
get_target_property(ARMPLAN_CERES_INCLUDES Ceres::ceres INTERFACE_INCLUDE_DIRECTORIES)
set(ARMPLAN_CERES_INCLUDES ${ARMPLAN_CERES_INCLUDES} PARENT_SCOPE)

# util: threads, files, numbers, hashing, clock, rng (internal headers only).
armplan_library(util util/numbers.cpp util/files.cpp util/outputs.cpp util/workers.cpp)
target_link_libraries(armplan_util PRIVATE Threads::Threads)

# core: the generic Problem, its evaluation log, the input error.
armplan_library(core core/problem.cpp core/evaluation_log.cpp core/pinned_genes.cpp)
target_link_libraries(armplan_core PRIVATE armplan::util)

# model: the arm (kinematics, inverse kinematics, recursive Newton-Euler).
armplan_library(model model/robot.cpp)
target_include_directories(armplan_model SYSTEM PRIVATE ${ARMPLAN_CERES_INCLUDES})
target_link_libraries(armplan_model PRIVATE Eigen3::Eigen)

add_subdirectory(trajectory)

# suite: the problem suite's generators (ids -> validated scenarios).
armplan_library(suite suite/suite.cpp)
target_link_libraries(armplan_suite PUBLIC armplan::trajectory PRIVATE armplan::util)

# io: scenario files (yaml-cpp), kept out of the problem.
armplan_library(io io/scenario_yaml.cpp)
target_link_libraries(armplan_io PUBLIC armplan::trajectory PRIVATE armplan::suite armplan::util yaml-cpp)

# optimizers: the Optimizer interface (non-virtual minimize), declared
# parameters, the registry, chains, random search, the hybrid and the tools
# the solver adapters share.
armplan_library(optimizers optimizers/optimizer.cpp optimizers/params.cpp optimizers/registry.cpp
  optimizers/parallel.cpp optimizers/random_search.cpp optimizers/chain.cpp
  optimizers/smooth_tools.cpp optimizers/hybrid_options.cpp optimizers/hybrid.cpp)
target_link_libraries(armplan_optimizers PUBLIC armplan::core PRIVATE armplan::util)

# ga: the paper's genetic algorithm.
armplan_library(ga ga/ga.cpp)
target_link_libraries(armplan_ga PUBLIC armplan::optimizers PRIVATE armplan::util)

add_subdirectory(solvers)
set(ARMPLAN_BACKEND_TARGETS ${ARMPLAN_BACKEND_TARGETS} PARENT_SCOPE)

# bench: a bench folder's records, their re-check, aggregates, statistics,
# tables and writers; no solver (post-processing links no backend).
armplan_library(bench bench/records.cpp bench/folder.cpp bench/aggregate.cpp bench/stats.cpp
  bench/writers.cpp bench/tables.cpp bench/references.cpp bench/ioh.cpp)
target_link_libraries(armplan_bench PUBLIC armplan::trajectory nlohmann_json::nlohmann_json
  PRIVATE armplan::io armplan::suite armplan::util)

# runner: the bench's scheduling, worker processes and MPI ranks. With MPI
# (ARMPLAN_WITH_MPI), `mpirun -n N armplan bench` shares the runs over the
# ranks (runner/mpi.cpp); without, a bench started under mpirun says so and
# stops (runner/no_mpi.cpp).
if(ARMPLAN_WITH_MPI)
  set(ARMPLAN_MPI_SOURCE runner/mpi.cpp)
else()
  set(ARMPLAN_MPI_SOURCE runner/no_mpi.cpp)
endif()
armplan_library(runner runner/runner.cpp runner/worker.cpp ${ARMPLAN_MPI_SOURCE})
target_link_libraries(armplan_runner PUBLIC armplan::bench
  PRIVATE armplan::solvers armplan::io armplan::util Threads::Threads)
if(ARMPLAN_WITH_MPI)
  target_link_libraries(armplan_runner PRIVATE MPI::MPI_CXX)
endif()

# solution: solution.json and trajectory.csv, written and read back.
armplan_library(solution solution/solution.cpp)
target_link_libraries(armplan_solution PUBLIC armplan::optimizers armplan::trajectory
  nlohmann_json::nlohmann_json PRIVATE armplan::bench armplan::io armplan::util)

add_subdirectory(app)

# armplan::armplan: everything a program on armplan links (as Ceres::ceres).
add_library(armplan_umbrella INTERFACE)
add_library(armplan::armplan ALIAS armplan_umbrella)
target_link_libraries(armplan_umbrella INTERFACE armplan::solvers armplan::runner armplan::bench
  armplan::solution armplan::io armplan::suite)
