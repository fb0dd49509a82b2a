include(GoogleTest)

function(armplan_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

armplan_test(trajectory_test armplan::problem Eigen3::Eigen)
armplan_test(kinematics_test armplan::problem)
armplan_test(dynamics_test armplan::problem Eigen3::Eigen)
armplan_test(criteria_test armplan::problem armplan::problem_io)
armplan_test(gradient_test armplan::problem)
armplan_test(scenario_test armplan::problem armplan::problem_io)
armplan_test(ga_test armplan::solvers armplan::problem)
armplan_test(cli_test armplan::problem)
target_compile_definitions(cli_test PRIVATE
  ARMPLAN_EXE="$<TARGET_FILE:armplan>"
  ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test armplan)
target_compile_definitions(scenario_test PRIVATE ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
armplan_test(solvers_test armplan::solvers armplan::problem)
armplan_test(bench_test armplan::bench armplan::problem)
armplan_test(plot_test armplan::app armplan::bench armplan::problem)
