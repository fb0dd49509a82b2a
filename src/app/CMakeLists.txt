# app: the armplan command (main.cpp) and what only it uses: figures
# (gnuplot), the HTML report, the Pareto front. Internal: nothing here is
# installed but the command.
armplan_library(app plot.cpp html_report.cpp pareto.cpp)
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE ARMPLAN_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ARMPLAN_GIT)
  set(ARMPLAN_GIT "unknown")
endif()
set_source_files_properties(html_report.cpp PROPERTIES COMPILE_DEFINITIONS
  "ARMPLAN_VERSION=\"${PROJECT_VERSION}\";ARMPLAN_GIT=\"${ARMPLAN_GIT}\"")
target_link_libraries(armplan_app PUBLIC armplan::bench armplan::solution armplan::io
  PRIVATE armplan::solvers armplan::util)

add_executable(armplan main.cpp cli.cpp solve_commands.cpp paper.cpp bench_commands.cpp)
target_include_directories(armplan PRIVATE ${PROJECT_SOURCE_DIR}/src)
if(ARMPLAN_WITH_MPI)
  # MPI first on the link line, so first in the symbol search order: MUMPS'
  # sequential build (under Ipopt) exports stubs of MPI_Init, MPI_Comm_rank,
  # MPI_Finalize and MPI_Wtime that would otherwise answer the bench's calls
  # (every rank "rank 0"). runner/mpi.cpp checks its rank against the
  # launcher's at start.
  set(ARMPLAN_MPI_FIRST MPI::MPI_CXX)
endif()
target_link_libraries(armplan PRIVATE ${ARMPLAN_MPI_FIRST} armplan::app armplan::solvers
  armplan::runner armplan::bench armplan::suite armplan::util CLI11::CLI11)
