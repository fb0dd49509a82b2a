// The threads of Problem::fitness_batch: a small pool whose idle workers
// sleep on a condition variable (OpenMP's default in libgomp spins: on a
// loaded machine a two-thread GA took 2x the CPU of one thread). One pool per
// calling thread (thread_local), so concurrent runs (bench --jobs) each have
// their own, as OpenMP gave each its own team.
#pragma once

#include <functional>

namespace armplan {

// fn(i) for every i in [0, count), on `threads` threads (the caller is one of
// them), in chunks of `chunk` indices taken in turn; returns when all are
// done. The first exception thrown by fn is rethrown here (the other indices
// still run). With threads <= 1 (or no more than one chunk) it runs in the
// caller alone, and an exception ends it at once.
void parallel_for(long count, int threads, long chunk, const std::function<void(long)>& fn);

}  // namespace armplan
