# trajectory: the scenario, the via-point trajectory and the trajectory
# problem (criteria, smooth form, verification, the exchange method), with its
# SIMD kernels.
armplan_library(trajectory
  trajectory.cpp
  scenario.cpp
  trajectory_problem.cpp
  verification.cpp
  exchange.cpp
  retiming.cpp
  smooth_form.cpp
  simd_fitness.cpp
  simd_avx2.cpp
  simd_avx512.cpp
  smooth_tangents.cpp
  smooth_tangents_avx2.cpp
  smooth_tangents_avx512.cpp)
target_link_libraries(armplan_trajectory PUBLIC armplan::core armplan::model
  PRIVATE armplan::util Eigen3::Eigen)
target_include_directories(armplan_trajectory SYSTEM PRIVATE ${ARMPLAN_CERES_INCLUDES})
# The SIMD fitness kernels (simd_fitness.hpp): xsimd's batch types from
# Debian (libxsimd-dev, header-only), one translation unit per instruction
# set with that set's flags; simd_fitness.cpp picks one at run time, so the
# rest of armplan stays baseline x86-64.
# Its headers only (its CMake target would add xtl to every link line).
find_package(xsimd 8 REQUIRED)
get_target_property(ARMPLAN_XSIMD_INCLUDES xsimd INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(armplan_trajectory SYSTEM PRIVATE ${ARMPLAN_XSIMD_INCLUDES})
set_source_files_properties(simd_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
# -Wno-maybe-uninitialized: GCC 12's own avx512fintrin.h warns on its
# deliberately undefined registers (_mm512_undefined_pd; GCC bug 105593).
set_source_files_properties(simd_avx512.cpp PROPERTIES COMPILE_OPTIONS
  "-mavx512f;-mavx512dq;-mavx512cd;-mavx512bw;-mavx512vl;-mavx2;-mfma;$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
# The smooth form's derivative kernel (smooth_tangents.hpp): one source,
# three files, three instruction sets, contraction off in all (the same bits).
set_source_files_properties(smooth_tangents.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
set_source_files_properties(smooth_tangents_avx2.cpp PROPERTIES COMPILE_OPTIONS
  "-mavx2;-mfma;-ffp-contract=off")
set_source_files_properties(smooth_tangents_avx512.cpp PROPERTIES COMPILE_OPTIONS
  "-mavx512f;-mavx512dq;-mavx512cd;-mavx512bw;-mavx512vl;-mavx2;-mfma;-ffp-contract=off")
