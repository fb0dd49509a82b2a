# An out-of-tree project that uses an installed armplan:
#   cmake -S examples/custom-solver -B build-es -DCMAKE_PREFIX_PATH=P
#   cmake --build build-es && build-es/custom_solver out-es
# (P: the prefix of `cmake --install build --prefix P`). tests/CMakeLists.txt
# builds and runs it against a temporary install (ctest's CustomSolverExample).
cmake_minimum_required(VERSION 3.20)
project(armplan_custom_solver LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(armplan 0.1 REQUIRED)
message(STATUS "armplan ${armplan_VERSION}, backends: ${armplan_BACKENDS}")

add_executable(custom_solver one_plus_one_es.cpp)
target_link_libraries(custom_solver PRIVATE armplan::armplan)
