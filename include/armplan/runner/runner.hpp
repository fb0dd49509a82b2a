// The bench runner: the runs of a bench Config (armplan/bench/bench.hpp) in
// parallel threads, worker processes (solvers that are not thread-safe, or
// --isolate) or the ranks of an MPI job, each record appended to runs.jsonl
// as it finishes, then the outputs written.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include "armplan/bench/bench.hpp"

namespace armplan::bench {

// Validates (throws InputError), runs what is not done yet, writes every
// output. Returns the number of runs lost to a crash or a timeout (or, under
// MPI, with their rank). Started under mpirun, the ranks share the runs
// (run_mpi); on every rank but 0, run() serves rank 0 and returns kServedRank
// when it is done (that process has nothing to report).
int run(const Config& config, std::ostream& progress);
inline constexpr int kServedRank = -1;

// ---- MPI (src/runner/mpi.cpp; src/runner/no_mpi.cpp when built without MPI) ----

// The rank a launcher (Open MPI's mpirun, MPICH's Hydra, a PMIx launcher
// such as srun --mpi=pmix) gave this process in its environment; none when
// not started by one. Whether or not armplan was built with MPI.
std::optional<int> launcher_rank();
inline bool mpi_launched() { return launcher_rank().has_value(); }
// The bench on the ranks of MPI_COMM_WORLD: rank 0 opens the session, hands
// out one run at a time to each rank that asks (itself included, on a
// thread of its own), appends every record to runs.jsonl as it arrives and
// writes the outputs; the other ranks run what they are given. A rank
// silent for Config::rank_timeout_s is lost, its run re-queued once (a
// second loss is recorded as status "lost: ..."), events.jsonl and the
// summary say so. Throws, like run(), when the bench cannot start.
int run_mpi(const Config& config, std::ostream& progress);
// The end of a process that ran a bench: `status` back, after MPI_Finalize;
// when a rank was lost (it may never reach MPI_Finalize) the job is ended
// with MPI_Abort(status) instead, after stdout and stderr are flushed.
// Without MPI it only returns `status`.
int end_mpi(int status);

// One run of a bench, in this process: what a worker process does (armplan
// bench-worker). The budget and polish_top are those of `c`.
RunRecord execute_job(const Config& c, const std::string& scenario, const std::string& solver,
                      std::uint64_t seed);

}  // namespace armplan::bench
