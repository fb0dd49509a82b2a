find_package(NLopt REQUIRED)
add_library(armplan_nlopt nlopt_solver.cpp)
add_library(armplan::nlopt ALIAS armplan_nlopt)
target_link_libraries(armplan_nlopt PUBLIC armplan::optimizers PRIVATE NLopt::nlopt)
