find_package(NLopt REQUIRED)
armplan_library(nlopt nlopt_solver.cpp)
target_link_libraries(armplan_nlopt PUBLIC armplan::optimizers PRIVATE armplan::util NLopt::nlopt)
