// The runner's parts, shared by its two drivers: the thread pool of one
// process (src/runner/runner.cpp, run()) and the ranks of an MPI job
// (src/runner/mpi.cpp). Internal to armplan::bench.
//
// A bench session: validate the configuration, open (or resume) the folder,
// list the jobs not done yet; each finished run is appended to runs.jsonl at
// once (what is written is never lost); at the end the references and every
// output are written from all the folder's runs.
#pragma once

#include <chrono>
#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "armplan/bench/bench.hpp"
#include "armplan/bench/references.hpp"
#include "armplan/optimizers/optimizer.hpp"
#include "armplan/trajectory/scenario.hpp"
#include "util/files.hpp"

namespace armplan::bench::detail {

struct Job {
  std::string scenario, solver;
  std::uint64_t seed = 0;
};

// Scenarios and solvers made once per process and shared by its runs. Made
// on first use, so not to be called from several threads for a name not yet
// made: the thread pool's are all made first (validate, in open_session).
struct Prepared {
  std::map<std::string, Scenario> scenarios;
  std::map<std::string, std::unique_ptr<Optimizer>> solvers;
  const Scenario& scenario(const std::string& name);  // made on first use
  const Optimizer& solver(const std::string& spec);   // made on first use
};

// Whether every run goes in a worker process: with --isolate, or a
// --timeout (only a process can be stopped), when there is a worker.
bool isolated(const Config& c);

// A run's record: in this process, or in a worker process
// (`c.worker bench-worker ...`) when `in_worker`, where a signal or the
// timeout loses the run only (status "crashed: ..." / "timeout: ...").
RunRecord run_job(const Config& c, Prepared& p, const Job& j, bool in_worker);

// A record for a run lost with its worker (status says how); no result.
RunRecord lost_run(const Job& j, const Config& c, const std::string& status, double wall);
// The run in a worker process of its own (Config::worker); a signal, a
// timeout or a broken record is a lost run (status crashed/timeout/lost).
RunRecord execute_in_worker(const Config& c, const Job& job);

struct Session {
  Config c;
  References refs;
  Prepared p;
  std::vector<RunRecord> done;  // the folder's runs, then this session's
  std::vector<Job> jobs;        // not done yet, in the order of the configuration
  int lost = 0;                 // of this session's runs
  // Appends a finished run to runs.jsonl (flushed, checked) and to `done`.
  void append(RunRecord r);
  // Appends an event (a rank lost, a run re-queued) to events.jsonl, which
  // the summary reports.
  void event(const nlohmann::ordered_json& e);

  std::string runs_file;
  std::ofstream out;
  FolderLock lock;  // held until the session ends: one writer per folder
};

// Validates (InputError), opens or resumes config.out, measures the cost
// weights and lists the pending jobs; nothing is run.
std::unique_ptr<Session> open_session(const Config& config, std::ostream& progress);
// References and outputs from every run of the folder; returns how many
// planned runs have no result.
int close_session(Session& s, std::ostream& progress);

class Progress {
 public:
  Progress(std::ostream& os, size_t total);
  void finished_one();
  ~Progress();

 private:
  void show();
  std::ostream& os_;
  size_t total_, finished_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace armplan::bench::detail
