add_executable(armplan_micro micro.cpp)
target_link_libraries(armplan_micro PRIVATE armplan::bench armplan::solvers armplan::ga armplan::problem
  benchmark::benchmark)
