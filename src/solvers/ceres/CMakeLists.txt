armplan_library(ceres ceres_solver.cpp)
target_link_libraries(armplan_ceres PUBLIC armplan::optimizers PRIVATE armplan::util Ceres::ceres)
