# armplan::ga: the paper's genetic algorithm.
add_library(armplan_ga ga.cpp)
add_library(armplan::ga ALIAS armplan_ga)
target_link_libraries(armplan_ga PUBLIC armplan::optimizers)
