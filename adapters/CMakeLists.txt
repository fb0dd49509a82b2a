# armplan::solvers: the registry of every solver. Each backend is its own
# target in a subfolder (adapters/nlopt, adapters/ipopt, adapters/ceres,
# adapters/pagmo) linked in here.
add_library(armplan_solvers solvers.cpp)
add_library(armplan::solvers ALIAS armplan_solvers)
target_link_libraries(armplan_solvers PUBLIC armplan::optimizers armplan::ga)
