// A build without MPI (ARMPLAN_WITH_MPI=OFF or no MPI found): a bench
// started under mpirun stops with an error instead of having every rank run
// the whole bench into the same folder.
#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/core/input_error.hpp"

namespace armplan::bench {

int run_mpi(const Config&, std::ostream&) {
  throw InputError("started under mpirun, but this armplan was built without MPI "
                   "(configure with Open MPI installed, -DARMPLAN_WITH_MPI=ON)");
}

int end_mpi(int status) { return status; }

}  // namespace armplan::bench
