# armplan::problem: the problem defined once (Eigen and Ceres' header-only Jet),
# its evaluation log and the strict number parser.
add_library(armplan_problem
  numbers.cpp
  files.cpp
  problem.cpp
  pinned_genes.cpp
  evaluation_log.cpp
  workers.cpp
  robot.cpp
  trajectory.cpp
  scenario.cpp
  suite.cpp
  trajectory_problem.cpp
  simd_fitness.cpp
  simd_avx2.cpp
  simd_avx512.cpp
  smooth_tangents.cpp
  smooth_tangents_avx2.cpp
  smooth_tangents_avx512.cpp)
add_library(armplan::problem ALIAS armplan_problem)
# The SIMD fitness kernels (simd_fitness.hpp): xsimd's batch types from
# Debian (libxsimd-dev, header-only), one translation unit per instruction
# set with that set's flags; simd_fitness.cpp picks one at run time, so the
# rest of armplan stays baseline x86-64.
# Its headers only (its CMake target would add xtl to every link line).
find_package(xsimd 8 REQUIRED)
get_target_property(ARMPLAN_XSIMD_INCLUDES xsimd INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(armplan_problem SYSTEM PRIVATE ${ARMPLAN_XSIMD_INCLUDES})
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
target_include_directories(armplan_problem PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/armplan>)
target_link_libraries(armplan_problem PUBLIC Eigen3::Eigen PRIVATE Threads::Threads)
# Ceres' header-only Jet (ceres/jet.h) is the autodiff scalar of the problem:
# its headers, not its library (only adapters/ceres links Ceres).
get_target_property(ARMPLAN_CERES_INCLUDES Ceres::ceres INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(armplan_problem SYSTEM PUBLIC ${ARMPLAN_CERES_INCLUDES})
target_compile_features(armplan_problem PUBLIC cxx_std_20)

# armplan::problem_io: scenario files (yaml-cpp), kept out of the core.
add_library(armplan_problem_io io/scenario_yaml.cpp)
add_library(armplan::problem_io ALIAS armplan_problem_io)
target_link_libraries(armplan_problem_io PUBLIC armplan::problem PRIVATE yaml-cpp)
