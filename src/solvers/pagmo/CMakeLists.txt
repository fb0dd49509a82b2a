find_package(Pagmo REQUIRED)
armplan_library(pagmo pagmo_solver.cpp)
target_link_libraries(armplan_pagmo PUBLIC armplan::optimizers PRIVATE armplan::util Pagmo::pagmo)
