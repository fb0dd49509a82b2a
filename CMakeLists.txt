cmake_minimum_required(VERSION 3.20)
project(armplan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(ARMPLAN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ARMPLAN_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
# libFuzzer programs of the readers (tests/fuzz); clang only. Build every
# target with -fsanitize=fuzzer-no-link (and the sanitizers) so that the
# readers' code is instrumented: scripts/run.sh asan does.
option(ARMPLAN_BUILD_FUZZERS "Build the libFuzzer targets (clang)" OFF)
if(ARMPLAN_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ARMPLAN_BUILD_FUZZERS=ON needs clang (CXX=clang++)")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres REQUIRED)
# Optional: MPI for `mpirun -n N armplan bench` (Open MPI from Debian:
# libopenmpi-dev, openmpi-bin).
# The C API from C++ (no MPI C++ bindings: they are deprecated and not needed).
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
option(ARMPLAN_WITH_MPI "Run benches under mpirun (needs MPI)" ${MPI_CXX_FOUND})
if(ARMPLAN_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "ARMPLAN_WITH_MPI=ON but no MPI was found (apt-get install libopenmpi-dev)")
endif()

# problem/ uses Ceres' header-only Jet type (ceres/jet.h) as its autodiff
# scalar and declares the include path in problem/CMakeLists.txt; Ceres'
# library is linked only by adapters/ceres.

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(problem)
add_subdirectory(ga)
add_subdirectory(optimizers)
add_subdirectory(adapters)
add_subdirectory(bench)
add_subdirectory(app)
if(ARMPLAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
