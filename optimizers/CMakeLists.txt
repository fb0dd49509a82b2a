# armplan::optimizers: the Optimizer interface (non-virtual minimize), declared
# parameters, the registry, chains, random search and shared solver tools.
add_library(armplan_optimizers optimizer.cpp params.cpp registry.cpp parallel.cpp
  random_search.cpp chain.cpp smooth_tools.cpp hybrid.cpp)
add_library(armplan::optimizers ALIAS armplan_optimizers)
target_link_libraries(armplan_optimizers PUBLIC armplan::problem)
