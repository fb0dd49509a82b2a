# One target per solver backend; armplan::solvers is the registry of them all.
add_subdirectory(nlopt)
add_subdirectory(ipopt)
add_subdirectory(ceres)
add_subdirectory(pagmo)

add_library(armplan_solvers solvers.cpp)
add_library(armplan::solvers ALIAS armplan_solvers)
target_link_libraries(armplan_solvers PUBLIC armplan::optimizers armplan::ga
  PRIVATE armplan::nlopt armplan::ipopt armplan::ceres armplan::pagmo)
