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
include(GNUInstallDirs)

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
find_package(Ceres REQUIRED)  # the model needs its header-only Jet in any case

# The solver backends are optional: each is ON when its library is found
# (set it OFF to build without it; ON without the library is an error). The
# registry (`armplan list`) lists what was built.
find_package(NLopt QUIET)
find_package(Pagmo QUIET)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
endif()
option(ARMPLAN_WITH_NLOPT "NLopt's solvers (nlopt:*)" ${NLopt_FOUND})
option(ARMPLAN_WITH_IPOPT "Ipopt (ipopt, ga>ipopt; pkg-config ipopt)" ${IPOPT_FOUND})
option(ARMPLAN_WITH_CERES "Ceres' gradient solvers (ceres:*)" ON)
option(ARMPLAN_WITH_PAGMO "pagmo2's algorithms (pagmo:*)" ${Pagmo_FOUND})
set(ARMPLAN_ALL_BACKENDS ON)
foreach(b NLOPT IPOPT CERES PAGMO)
  if(NOT ARMPLAN_WITH_${b})
    set(ARMPLAN_ALL_BACKENDS OFF)
  endif()
endforeach()
# Reproducible runs: with ATLAS's LAPACK and BLAS (the liblapack.so.3 and
# libblas.so.3 alternatives where libatlas3-base is installed: libceres3
# depends on it), Ipopt's polish went two ways from the same seed, the
# callbacks' values identical until Ipopt's step differed (benchmarks/README.md,
# "Reproducibility"). With this ON, every program that links Ipopt
# (armplan, the tests, the Python module, a program built on the installed
# package) needs Debian's reference LAPACK and BLAS (liblapack3, libblas3)
# ahead of every other library and finds them on its run path, so that
# their routines are the ones every library calls, ATLAS's
# libf77blas.so.3 (which Ceres links) included: the same run every time.
option(ARMPLAN_REFERENCE_BLAS_LAPACK
  "Programs that link Ipopt load Debian's reference LAPACK and BLAS (liblapack3, libblas3), whatever the alternatives" ON)
set(ARMPLAN_REFERENCE_LAPACK_DIR /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/lapack)
set(ARMPLAN_REFERENCE_BLAS_DIR /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/blas)
if(ARMPLAN_WITH_IPOPT AND ARMPLAN_REFERENCE_BLAS_LAPACK)
  foreach(f ${ARMPLAN_REFERENCE_LAPACK_DIR}/liblapack.so.3 ${ARMPLAN_REFERENCE_BLAS_DIR}/libblas.so.3)
    if(NOT EXISTS ${f})
      message(FATAL_ERROR "ARMPLAN_REFERENCE_BLAS_LAPACK=ON: no ${f} (apt-get install liblapack3 "
                          "libblas3, or -DARMPLAN_REFERENCE_BLAS_LAPACK=OFF)")
    endif()
  endforeach()
endif()
# Optional: MPI for `mpirun -n N armplan bench` (Open MPI from Debian:
# libopenmpi-dev, openmpi-bin).
# The C API from C++ (no MPI C++ bindings: they are deprecated and not needed).
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
option(ARMPLAN_WITH_MPI "Run benches under mpirun (needs MPI)" ${MPI_CXX_FOUND})
if(ARMPLAN_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "ARMPLAN_WITH_MPI=ON but no MPI was found (apt-get install libopenmpi-dev)")
endif()

# The test suite and the micro-benchmarks run every backend's solvers: on by
# default only when every backend is built.
option(ARMPLAN_BUILD_TESTS "Build the test suite (needs every backend)" ${ARMPLAN_ALL_BACKENDS})
option(ARMPLAN_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ${ARMPLAN_ALL_BACKENDS})
if((ARMPLAN_BUILD_TESTS OR ARMPLAN_BUILD_BENCH) AND NOT ARMPLAN_ALL_BACKENDS)
  message(FATAL_ERROR "the tests and micro-benchmarks need every backend: pass "
                      "-DARMPLAN_BUILD_TESTS=OFF -DARMPLAN_BUILD_BENCH=OFF with a backend OFF")
endif()

# The Python module (python/, module `armplan`): pybind11 and Python's
# headers from Debian (pybind11-dev, python3-dev); ON when they are found.
# The interpreter is Debian's /usr/bin/python3 unless -DPython_EXECUTABLE=...
# is given: the one whose numpy, scipy and pytest the set-up installs (a
# pyenv or venv python3 first on PATH would not see them).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
option(ARMPLAN_WITH_PYTHON "The Python module armplan (pybind11)" ${pybind11_FOUND})

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(src)
if(ARMPLAN_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(benchmarks)
  endif()
endif()
if(ARMPLAN_WITH_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)
if(ARMPLAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
