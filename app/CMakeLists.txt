# armplan::app: output formats; the armplan command.
add_library(armplan_app report.cpp plot.cpp html_report.cpp pareto.cpp)
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE ARMPLAN_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ARMPLAN_GIT)
  set(ARMPLAN_GIT "unknown")
endif()
set_source_files_properties(html_report.cpp PROPERTIES COMPILE_DEFINITIONS
  "ARMPLAN_VERSION=\"${PROJECT_VERSION}\";ARMPLAN_GIT=\"${ARMPLAN_GIT}\"")
add_library(armplan::app ALIAS armplan_app)
target_link_libraries(armplan_app PUBLIC armplan::problem armplan::problem_io armplan::optimizers
                      armplan::bench armplan::solvers nlohmann_json::nlohmann_json)

add_executable(armplan main.cpp)
if(ARMPLAN_WITH_MPI)
  # MPI first on the link line, so first in the symbol search order: MUMPS'
  # sequential build (under Ipopt) exports stubs of MPI_Init, MPI_Comm_rank,
  # MPI_Finalize and MPI_Wtime that would otherwise answer the bench's calls
  # (every rank "rank 0"). bench/mpi.cpp checks its rank against the
  # launcher's at start.
  set(ARMPLAN_MPI_FIRST MPI::MPI_CXX)
endif()
target_link_libraries(armplan PRIVATE ${ARMPLAN_MPI_FIRST} armplan::app armplan::solvers armplan::bench
                      CLI11::CLI11)
