# `cmake --install build --prefix P`: the headers (P/include/armplan/...), the
# static libraries, the armplan command, the scenarios and suites, and
# armplanConfig.cmake with namespaced targets, so that another project's
# `find_package(armplan)` gets armplan::problem, armplan::problem_io,
# armplan::optimizers, armplan::ga, armplan::solvers, armplan::bench and
# armplan::app (examples/custom-solver does). The libraries are static: the
# config finds their dependencies again (cmake/armplanConfig.cmake.in).
include(CMakePackageConfigHelpers)

set(ARMPLAN_EXPORTED armplan_problem armplan_problem_io armplan_optimizers armplan_ga
  armplan_solvers armplan_bench armplan_app ${ARMPLAN_BACKEND_TARGETS})
foreach(t IN LISTS ARMPLAN_EXPORTED)
  string(REPLACE "armplan_" "" short ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${short} OUTPUT_NAME ${t})
endforeach()

install(TARGETS ${ARMPLAN_EXPORTED} EXPORT armplanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/armplan)
install(TARGETS armplan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir problem optimizers ga adapters bench app)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/armplan/${dir}
    FILES_MATCHING PATTERN "*.hpp" PATTERN "micro" EXCLUDE)
endforeach()
install(DIRECTORY scenarios suites DESTINATION ${CMAKE_INSTALL_DATADIR}/armplan)

set(ARMPLAN_CONFIG_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/armplan)
install(EXPORT armplanTargets NAMESPACE armplan:: DESTINATION ${ARMPLAN_CONFIG_DIR})
configure_package_config_file(cmake/armplanConfig.cmake.in
  ${PROJECT_BINARY_DIR}/armplanConfig.cmake INSTALL_DESTINATION ${ARMPLAN_CONFIG_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/armplanConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/armplanConfig.cmake
  ${PROJECT_BINARY_DIR}/armplanConfigVersion.cmake DESTINATION ${ARMPLAN_CONFIG_DIR})
