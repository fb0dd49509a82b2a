include(GoogleTest)

function(armplan_test name)
  add_executable(${name} ${name}.cpp)
  # Tests see the internal headers (src/) too, and Ceres' Jet.
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(${name} SYSTEM PRIVATE ${ARMPLAN_CERES_INCLUDES})
  target_link_libraries(${name} PRIVATE ${ARGN} armplan::io armplan::suite armplan::util Eigen3::Eigen
    GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

armplan_test(trajectory_test armplan::trajectory Eigen3::Eigen)
armplan_test(kinematics_test armplan::trajectory)
armplan_test(dynamics_test armplan::trajectory Eigen3::Eigen)
armplan_test(criteria_test armplan::trajectory armplan::io armplan::suite)
armplan_test(gradient_test armplan::trajectory armplan::io armplan::suite)
armplan_test(workers_test armplan::trajectory armplan::io armplan::suite)
armplan_test(simd_test armplan::trajectory armplan::io armplan::suite)
target_compile_definitions(simd_test PRIVATE ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(gradient_test PRIVATE ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
armplan_test(scenario_test armplan::trajectory armplan::io armplan::suite)
armplan_test(ga_test armplan::solvers armplan::trajectory)
foreach(t cli_test bad_inputs_test)
  armplan_test(${t} armplan::trajectory armplan::io armplan::suite)
  target_compile_definitions(${t} PRIVATE
    ARMPLAN_EXE="$<TARGET_FILE:armplan>"
    ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${t} armplan)
endforeach()
target_compile_definitions(scenario_test PRIVATE ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(t solvers_test chain_test log_test hybrid_test hybrid_limits_test)
  armplan_test(${t} armplan::solvers armplan::trajectory armplan::bench armplan::solution)
  # The suite's references file (an oracle of the hybrid's tests).
  target_compile_definitions(${t} PRIVATE ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
foreach(t exchange_test limits_test)
  armplan_test(${t} armplan::solvers armplan::trajectory NLopt::nlopt)
endforeach()
armplan_test(pareto_test armplan::app armplan::solvers armplan::trajectory)
foreach(t bench_test bench_folder_test folder_guard_test references_test)
  armplan_test(${t} armplan::runner armplan::bench armplan::trajectory)
  target_compile_definitions(${t} PRIVATE ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ARMPLAN_EXE="$<TARGET_FILE:armplan>")
  add_dependencies(${t} armplan)
endforeach()
armplan_test(plot_test armplan::runner armplan::app armplan::bench armplan::trajectory)
target_compile_definitions(plot_test PRIVATE ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
armplan_test(suite_test armplan::trajectory armplan::io armplan::suite)
target_compile_definitions(suite_test PRIVATE ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
armplan_test(stats_test armplan::bench)
armplan_test(report_test armplan::runner armplan::app armplan::bench armplan::trajectory)
target_compile_definitions(report_test PRIVATE ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(ARMPLAN_WITH_MPI AND MPIEXEC_EXECUTABLE)
  # mpirun against the serial bench; needs mpirun (openmpi-bin).
  armplan_test(mpi_test)
  target_link_libraries(mpi_test PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(mpi_test PRIVATE ARMPLAN_EXE="$<TARGET_FILE:armplan>"
    ARMPLAN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(mpi_test armplan)
endif()
add_subdirectory(fuzz)

# The SIMD objects share no function with vector instructions with the
# rest of armplan (tests/simd_symbols.sh says why).
add_test(NAME Simd.NoVectorCodeSharedWithBaseline
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/simd_symbols.sh $<TARGET_FILE:armplan_trajectory>
          $<TARGET_FILE:armplan_util> $<TARGET_FILE:armplan_core> $<TARGET_FILE:armplan_model>
          $<TARGET_FILE:armplan_suite> $<TARGET_FILE:armplan_io>
          $<TARGET_FILE:armplan_optimizers> $<TARGET_FILE:armplan_ga> $<TARGET_FILE:armplan_solvers>
          $<TARGET_FILE:armplan_bench> $<TARGET_FILE:armplan_runner> $<TARGET_FILE:armplan_solution>
          $<TARGET_FILE:armplan_app> $<TARGET_FILE:armplan_ipopt> $<TARGET_FILE:armplan_nlopt> $<TARGET_FILE:armplan_ceres>
          $<TARGET_FILE:armplan_pagmo>)

# The C++ package: cmake --install into a temporary prefix, then
# examples/custom-solver built against it with find_package(armplan) and run.
# Not in a sanitizer build (its installed libraries need the sanitizer's
# runtime, which the example does not link): -DARMPLAN_TEST_PACKAGE=OFF.
option(ARMPLAN_TEST_PACKAGE "Test the install and examples/custom-solver" ON)
if(ARMPLAN_TEST_PACKAGE)
  add_test(NAME Package.CustomSolverExample
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/custom_solver.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(Package.CustomSolverExample PROPERTIES TIMEOUT 900)
endif()

# The Python module (pytest), and the Python example (scipy beside the GA).
if(ARMPLAN_WITH_PYTHON)
  set(ARMPLAN_PY_ENV "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "ARMPLAN_EXE=$<TARGET_FILE:armplan>")
  add_test(NAME Python.pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.pytest PROPERTIES ENVIRONMENT "${ARMPLAN_PY_ENV}" TIMEOUT 600)
  add_test(NAME Python.ScipyExample
    COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/scipy_vs_ga.py --seeds 2
            --budget 4000 --out ${CMAKE_CURRENT_BINARY_DIR}/scipy-example)
  set_tests_properties(Python.ScipyExample PROPERTIES ENVIRONMENT "${ARMPLAN_PY_ENV}" TIMEOUT 600
    PASS_REGULAR_EXPRESSION "\\| python:slsqp \\|")
endif()
