find_package(PkgConfig REQUIRED)
if(NOT IPOPT_FOUND)
  pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET GLOBAL ipopt)
endif()
armplan_library(ipopt ipopt_solver.cpp)
target_link_libraries(armplan_ipopt PUBLIC armplan::optimizers PRIVATE armplan::util PkgConfig::IPOPT)
# Every program that links Ipopt loads Debian's reference LAPACK and BLAS
# (ARMPLAN_REFERENCE_BLAS_LAPACK, top-level CMakeLists.txt): both named
# first on its link line, so they are its first needed libraries and come
# before ATLAS's libf77blas.so.3 in the symbol search, and their folders on
# its run path.
if(ARMPLAN_REFERENCE_BLAS_LAPACK)
  target_link_options(armplan_ipopt INTERFACE
    "LINKER:-rpath,${ARMPLAN_REFERENCE_LAPACK_DIR}" "LINKER:-rpath,${ARMPLAN_REFERENCE_BLAS_DIR}"
    "LINKER:--push-state,--no-as-needed"
    "${ARMPLAN_REFERENCE_LAPACK_DIR}/liblapack.so.3" "${ARMPLAN_REFERENCE_BLAS_DIR}/libblas.so.3"
    "LINKER:--pop-state")
endif()
