find_package(Pagmo REQUIRED)
add_library(armplan_pagmo pagmo_solver.cpp)
add_library(armplan::pagmo ALIAS armplan_pagmo)
target_link_libraries(armplan_pagmo PUBLIC armplan::optimizers PRIVATE Pagmo::pagmo)
