# `cmake --install build --prefix P`: the public headers (P/include/armplan/,
# the umbrella <armplan/armplan.hpp>), the static libraries, the armplan
# command, the scenarios and suites, and armplanConfig.cmake, so that another
# project's `find_package(armplan)` gets armplan::armplan (everything) beside
# the per-folder targets (armplan::core, ::trajectory, ::solvers, ::bench,
# ::runner, ...; examples/custom-solver uses armplan::armplan). The libraries
# are static: the config finds their dependencies again
# (cmake/armplanConfig.cmake.in). Internal headers (src/) are not installed.
include(CMakePackageConfigHelpers)

set(ARMPLAN_EXPORTED armplan_util armplan_core armplan_model armplan_trajectory armplan_suite
  armplan_io armplan_optimizers armplan_ga armplan_solvers ${ARMPLAN_BACKEND_TARGETS}
  armplan_bench armplan_runner armplan_solution armplan_umbrella)
foreach(t IN LISTS ARMPLAN_EXPORTED)
  string(REPLACE "armplan_" "" short ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${short})
endforeach()
set_target_properties(armplan_umbrella PROPERTIES EXPORT_NAME armplan)

install(TARGETS ${ARMPLAN_EXPORTED} EXPORT armplanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS armplan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/armplan DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY scenarios suites DESTINATION ${CMAKE_INSTALL_DATADIR}/armplan)

set(ARMPLAN_CONFIG_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/armplan)
install(EXPORT armplanTargets NAMESPACE armplan:: DESTINATION ${ARMPLAN_CONFIG_DIR})
configure_package_config_file(cmake/armplanConfig.cmake.in
  ${PROJECT_BINARY_DIR}/armplanConfig.cmake INSTALL_DESTINATION ${ARMPLAN_CONFIG_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/armplanConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/armplanConfig.cmake
  ${PROJECT_BINARY_DIR}/armplanConfigVersion.cmake DESTINATION ${ARMPLAN_CONFIG_DIR})
