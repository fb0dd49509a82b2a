add_executable(armplan_micro micro.cpp)
target_include_directories(armplan_micro PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(armplan_micro PRIVATE armplan::armplan armplan::ga armplan::util
  benchmark::benchmark)
