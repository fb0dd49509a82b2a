# armplan::problem: the problem defined once (Eigen and Ceres' header-only Jet),
# its evaluation log and the strict number parser.
add_library(armplan_problem
  numbers.cpp
  files.cpp
  problem.cpp
  evaluation_log.cpp
  workers.cpp
  robot.cpp
  trajectory.cpp
  scenario.cpp
  suite.cpp
  trajectory_problem.cpp)
add_library(armplan::problem ALIAS armplan_problem)
target_include_directories(armplan_problem PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/armplan>)
target_link_libraries(armplan_problem PUBLIC Eigen3::Eigen PRIVATE Threads::Threads)
# Ceres' header-only Jet (ceres/jet.h) is the autodiff scalar of the problem:
# its headers, not its library (only adapters/ceres links Ceres).
get_target_property(ARMPLAN_CERES_INCLUDES Ceres::ceres INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(armplan_problem SYSTEM PUBLIC ${ARMPLAN_CERES_INCLUDES})
target_compile_features(armplan_problem PUBLIC cxx_std_20)

# armplan::problem_io: scenario files (yaml-cpp), kept out of the core.
add_library(armplan_problem_io io/scenario_yaml.cpp)
add_library(armplan::problem_io ALIAS armplan_problem_io)
target_link_libraries(armplan_problem_io PUBLIC armplan::problem PRIVATE yaml-cpp)
