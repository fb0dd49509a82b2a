// Worker processes: one run of a bench in a process of its own
// (`armplan bench-worker`), its record read back from a pipe; a crash or a
// timeout loses that run only.
// The bench runner: the session (validation, resume, the job list, cost
// weights, outputs: src/runner/session.hpp), worker processes, and the thread pool
// with its scheduler that runs a session in one process. Under mpirun the
// ranks of src/runner/mpi.cpp run the session instead.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <cmath>
#include <functional>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "armplan/solvers/solvers.hpp"
#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/bench/references.hpp"
#include "runner/session.hpp"
#include "bench/folder.hpp"
#include "bench/writers.hpp"
#include "armplan/optimizers/chain.hpp"
#include "optimizers/parallel.hpp"
#include "util/files.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "util/numbers.hpp"
#include "util/rng.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace armplan::bench::detail {
namespace {

// A signal's description (sigdescr_np: thread-safe, unlike strsignal).
std::string describe_signal(int sig) {
  const char* d = sigdescr_np(sig);
  return d ? d : "unknown signal";
}

}  // namespace

// Runs one job in a worker process: `c.worker bench-worker --scenario S
// --solver V --seed N --budget B --polish-top P` (no shell; nothing read from
// the bench folder, so a rank of an MPI job needs no shared file system for
// it), its record read from the worker's stdout. A signal or the timeout
// loses the run (a record says how); any other failure of the worker is an
// error of the bench.
RunRecord execute_in_worker(const Config& c, const detail::Job& job) {
  const std::string& scenario = job.scenario;
  const std::string& solver = job.solver;
  const std::uint64_t seed = job.seed;
  int fd[2];
  if (pipe2(fd, O_CLOEXEC) != 0) throw std::runtime_error("bench: cannot create a pipe");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fd[1], STDOUT_FILENO);
  std::vector<std::string> args = {c.worker,   "bench-worker", "--scenario",   scenario,
                                   "--solver",  solver,         "--seed",       std::to_string(seed),
                                   "--budget",  std::to_string(c.budget),
                                   "--polish-top", std::to_string(c.polish_top)};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = posix_spawn(&pid, c.worker.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(fd[1]);
  if (rc != 0) {
    close(fd[0]);
    throw std::runtime_error("bench: cannot start the worker '" + c.worker + "': " + std::strerror(rc));
  }
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::string output;
  bool timed_out = false;
  char buf[65536];
  while (true) {
    int wait_ms = -1;
    if (c.timeout_s > 0) {
      const double left = c.timeout_s - elapsed();
      if (left <= 0) {
        timed_out = true;
        break;
      }
      wait_ms = static_cast<int>(std::ceil(left * 1000));
    }
    pollfd p{fd[0], POLLIN, 0};
    const int n = poll(&p, 1, wait_ms);
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) continue;  // the deadline is checked above
    const ssize_t got = read(fd[0], buf, sizeof buf);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;  // end of output: the worker closed it or ended
    output.append(buf, static_cast<size_t>(got));
  }
  close(fd[0]);
  if (timed_out) kill(pid, SIGKILL);
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  const double wall = elapsed();
  if (timed_out) {
    std::ostringstream os;
    os << "timeout: killed after " << std::fixed << std::setprecision(1) << c.timeout_s << " s";
    return detail::lost_run(job, c, os.str(), wall);
  }
  if (WIFSIGNALED(st))
    return detail::lost_run(job, c,
                    "crashed: signal " + std::to_string(WTERMSIG(st)) + " (" +
                        describe_signal(WTERMSIG(st)) + ")", wall);
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
    throw std::runtime_error("bench: the worker of " + scenario + " / " + solver + " / seed " +
                             std::to_string(seed) + " failed (exit status " +
                             std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) + ")");
  try {
    // The record is the worker's last line (a library that prints to stdout
    // cannot break it).
    while (!output.empty() && (output.back() == '\n' || output.back() == '\r')) output.pop_back();
    const size_t nl = output.rfind('\n');
    return run_from_json(nlohmann::json::parse(nl == std::string::npos ? output : output.substr(nl + 1)));
  } catch (const std::exception& e) {
    throw std::runtime_error("bench: the worker of " + scenario + " / " + solver + " / seed " +
                             std::to_string(seed) + " wrote no valid record: " + e.what());
  }
}

}  // namespace armplan::bench::detail
