find_package(PkgConfig REQUIRED)
if(NOT IPOPT_FOUND)
  pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET GLOBAL ipopt)
endif()
add_library(armplan_ipopt ipopt_solver.cpp)
add_library(armplan::ipopt ALIAS armplan_ipopt)
target_link_libraries(armplan_ipopt PUBLIC armplan::optimizers PRIVATE PkgConfig::IPOPT)
# Every program that links Ipopt loads Debian's reference LAPACK
# (ARMPLAN_REFERENCE_LAPACK, top-level CMakeLists.txt).
if(ARMPLAN_REFERENCE_LAPACK)
  target_link_options(armplan_ipopt INTERFACE "LINKER:-rpath,${ARMPLAN_REFERENCE_LAPACK_DIR}")
endif()
