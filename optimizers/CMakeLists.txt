# armplan::optimizers: the Optimizer interface, the registry, random search.
add_library(armplan_optimizers optimizer.cpp random_search.cpp chain.cpp smooth_tools.cpp)
add_library(armplan::optimizers ALIAS armplan_optimizers)
target_link_libraries(armplan_optimizers PUBLIC armplan::problem PRIVATE OpenMP::OpenMP_CXX)
