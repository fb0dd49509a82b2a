// `mpirun -n 3 armplan bench` against the oracle of the same bench run in one
// process: the same records (timing aside) and the same summaries (time
// columns aside); a rank killed mid-bench, then --resume: every run once; a
// rank that hangs or dies under --enable-recovery: its run re-queued, the
// bench complete, the loss in events.jsonl and the summary.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_util.hpp"

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace fs = std::filesystem;
using armplan::testing_util::slurp;

namespace {

fs::path fresh(const std::string& name) { return armplan::testing_util::fresh_path("mpi", name); }

// A started command, stdout and stderr to files.
struct Child {
  pid_t pid = 0;
  fs::path out, err;
};

Child start(const std::vector<std::string>& args, const fs::path& log) {
  Child c{0, log.string() + ".out", log.string() + ".err"};
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, c.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (std::string& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  EXPECT_EQ(posix_spawnp(&c.pid, argv[0], &fa, nullptr, argv.data(), environ), 0) << args[0];
  posix_spawn_file_actions_destroy(&fa);
  return c;
}

// The exit status (128 + signal for a signal); -1 after 180 s (killed).
int finish(const Child& c) {
  int st = 0;
  for (int i = 0; i < 1800; ++i) {
    const pid_t r = waitpid(c.pid, &st, WNOHANG);
    if (r == c.pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  kill(c.pid, SIGKILL);
  waitpid(c.pid, &st, 0);
  return -1;
}

std::vector<std::string> mpirun(int n, std::vector<std::string> flags = {}) {
  std::vector<std::string> a = {ARMPLAN_MPIEXEC, "--allow-run-as-root", "--oversubscribe"};
  a.insert(a.end(), flags.begin(), flags.end());
  a.insert(a.end(), {"-n", std::to_string(n)});
  return a;
}

std::vector<std::string> bench(const std::vector<std::string>& prefix, const fs::path& out,
                               const std::vector<std::string>& options) {
  std::vector<std::string> a = prefix;
  a.push_back(ARMPLAN_EXE);
  a.push_back("bench");
  a.insert(a.end(), options.begin(), options.end());
  a.insert(a.end(), {"--out", out.string()});
  return a;
}

using Key = std::tuple<std::string, std::string, std::uint64_t>;

// runs.jsonl by (scenario, solver, seed), timing removed (the wall and CPU
// seconds; the CPU stamp, 7th field, of each history point); `count` gets
// how many records each key has.
std::map<Key, nlohmann::json> records(const fs::path& dir, std::map<Key, int>* count = nullptr) {
  std::map<Key, nlohmann::json> out;
  std::ifstream in(dir / "runs.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    nlohmann::json r = nlohmann::json::parse(line);
    r.erase("wall_time_s");
    r.erase("cpu_time_s");
    for (auto& h : r["history"])
      if (h.size() > 6) h.erase(6);
    const Key k{r["scenario"], r["solver"], r["seed"].get<std::uint64_t>()};
    if (count) ++(*count)[k];
    out[k] = r;
  }
  return out;
}

// summary.csv without its time columns (aRT on the CPU axis, median time).
std::string summary_csv_untimed(const fs::path& dir) {
  std::istringstream in(slurp(dir / "summary.csv"));
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (keep.empty())
      for (const std::string& h : cells)
        keep.push_back(h.find("cpu") == std::string::npos && h.find("time") == std::string::npos);
    for (size_t i = 0; i < cells.size(); ++i)
      if (i < keep.size() && keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

// summary.json without keys that name time or CPU.
nlohmann::json untimed(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json o = nlohmann::json::object();
    for (auto& [k, v] : j.items())
      if (k.find("cpu") == std::string::npos && k.find("time") == std::string::npos) o[k] = untimed(v);
    return o;
  }
  if (j.is_array())
    for (auto& v : j) v = untimed(v);
  return j;
}

// The pids of rank `rank` of the bench writing to `out` (a rank's command
// line names its --out; its worker processes' do not).
std::vector<pid_t> rank_pids(const fs::path& out, int rank) {
  std::vector<pid_t> pids;
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string cmd = slurp(e.path() / "cmdline"), env = slurp(e.path() / "environ");
    if (cmd.find(out.string()) == std::string::npos || cmd.find("mpirun") != std::string::npos ||
        cmd.find("orterun") != std::string::npos)
      continue;
    std::stringstream ss(env);
    for (std::string v; std::getline(ss, v, '\0');)
      if (v == want) pids.push_back(std::stoi(name));
  }
  return pids;
}

size_t lines(const fs::path& p) {
  std::ifstream in(p);
  size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

// Waits until `out`/runs.jsonl has `n` records, then signals rank 1.
void signal_rank_after(const fs::path& out, size_t n, int sig) {
  for (int i = 0; i < 600 && lines(out / "runs.jsonl") < n; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::vector<pid_t> pids = rank_pids(out, 1);
  ASSERT_EQ(pids.size(), 1u) << "rank 1 of " << out;
  ASSERT_EQ(kill(pids[0], sig), 0);
}

const std::vector<std::string> kSmall = {"--scenarios", "paper-free,paper-obstacle", "--solvers",
                                         "ga,nlopt:LN_COBYLA,ga>ipopt", "--seeds", "3",
                                         "--budget", "600"};
// 20 GA runs of about 0.1 s each: long enough to signal a rank mid-bench.
const std::vector<std::string> kLonger = {"--scenarios", "paper-free,paper-obstacle", "--solvers",
                                          "ga", "--seeds", "10", "--budget", "4000"};

}  // namespace

// The oracle: the same bench in one process. The MPI folders start from its
// cost_weights.json (weights are timed at bench start; equal weights make the
// fitness-equivalent columns comparable).
TEST(MpiBench, SameRecordsAndSummariesAsSerial) {
  const fs::path dir = fresh("same");
  fs::create_directories(dir);
  const fs::path serial = dir / "serial";
  ASSERT_EQ(finish(start(bench({}, serial, kSmall), dir / "serial")), 0);
  for (const bool isolate : {false, true}) {
    const fs::path m = dir / (isolate ? "mpi-isolate" : "mpi");
    fs::create_directories(m);
    fs::copy_file(serial / "cost_weights.json", m / "cost_weights.json");
    std::vector<std::string> o = kSmall;
    if (isolate) o.push_back("--isolate");
    const Child c = start(bench(mpirun(3), m, o), m.string() + "-log");
    ASSERT_EQ(finish(c), 0) << slurp(c.err);
    std::map<Key, int> count;
    const auto a = records(serial), b = records(m, &count);
    ASSERT_EQ(a.size(), 18u);
    ASSERT_EQ(b.size(), a.size());
    for (const auto& [k, n] : count) EXPECT_EQ(n, 1) << std::get<0>(k) << " " << std::get<1>(k);
    for (const auto& [k, r] : a) {
      ASSERT_TRUE(b.count(k));
      EXPECT_EQ(b.at(k), r) << std::get<0>(k) << " / " << std::get<1>(k) << " / " << std::get<2>(k);
    }
    EXPECT_EQ(summary_csv_untimed(m), summary_csv_untimed(serial));
    EXPECT_EQ(untimed(nlohmann::json::parse(slurp(m / "summary.json"))),
              untimed(nlohmann::json::parse(slurp(serial / "summary.json"))));
    EXPECT_EQ(slurp(m / "summary.md").find("ranks were lost"), std::string::npos);
  }
}

// Without --enable-recovery, Open MPI ends the job when a rank dies: every
// record written is kept, and --resume (under mpirun again) completes the
// bench with every run once, the same runs as a bench never killed.
TEST(MpiBench, KilledRankThenResume) {
  const fs::path dir = fresh("killed");
  const fs::path out = dir / "bench";
  fs::create_directories(dir);
  const Child c = start(bench(mpirun(3), out, kLonger), dir / "first");
  signal_rank_after(out, 3, SIGKILL);
  EXPECT_NE(finish(c), 0);
  std::map<Key, int> count;
  const size_t before = records(out, &count).size();
  EXPECT_LT(before, 20u);
  for (const auto& [k, n] : count) EXPECT_EQ(n, 1);
  std::vector<std::string> o = kLonger;
  o.push_back("--resume");
  const Child r = start(bench(mpirun(2), out, o), dir / "resume");
  ASSERT_EQ(finish(r), 0) << slurp(r.err);
  EXPECT_NE(slurp(r.err).find("resuming: " + std::to_string(before) + " runs already done"),
            std::string::npos)
      << slurp(r.err);
  count.clear();
  const auto all = records(out, &count);
  EXPECT_EQ(all.size(), 20u);
  for (const auto& [k, n] : count) EXPECT_EQ(n, 1);
  // The same runs as a serial bench of the configuration.
  const fs::path serial = dir / "serial";
  ASSERT_EQ(finish(start(bench({}, serial, kLonger), dir / "serial")), 0);
  EXPECT_EQ(records(serial), all);
}

// A run that would go on for minutes (a GA with a budget of 10^7) under
// --timeout 1: each rank runs it in a worker process and kills it at the
// timeout; the runs are recorded as timeout, no rank is lost, rank 0 does not
// wait, the exit status says runs were lost.
TEST(MpiBench, TimeoutKillsTheRunNotTheRank) {
  const fs::path dir = fresh("timeout");
  const fs::path out = dir / "bench";
  fs::create_directories(dir);
  const auto t0 = std::chrono::steady_clock::now();
  const Child c = start(bench(mpirun(3), out,
                              {"--scenarios", "paper-free", "--solvers", "ga", "--seeds", "3",
                               "--budget", "10000000", "--timeout", "1"}),
                        dir / "log");
  EXPECT_EQ(finish(c), 3) << slurp(c.err);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60);
  const auto all = records(out);
  ASSERT_EQ(all.size(), 3u);
  for (const auto& [k, r] : all) EXPECT_EQ(r["status"], "timeout: killed after 1.0 s");
  EXPECT_FALSE(fs::exists(out / "events.jsonl"));
  EXPECT_NE(slurp(out / "summary.md").find("3 runs have no result"), std::string::npos);
}

// A rank that hangs (SIGSTOP) or, under mpirun --enable-recovery, dies: the
// other ranks go on, rank 0 gives it up after --rank-timeout, its run is
// re-queued once and done by another rank; the bench completes (status 0:
// no run lost), events.jsonl and summary.md say which rank was lost; a
// stopped rank is continued at the end and finalizes with the others.
class MpiLostRank : public ::testing::TestWithParam<std::tuple<bool, int>> {};

TEST_P(MpiLostRank, RunRequeuedBenchComplete) {
  const auto [recovery, sig] = GetParam();
  const fs::path dir = fresh(std::string(recovery ? "recovery-" : "default-") + std::to_string(sig));
  const fs::path out = dir / "bench";
  fs::create_directories(dir);
  std::vector<std::string> o = kLonger;
  o.insert(o.end(), {"--rank-timeout", "3"});
  const Child c = start(bench(mpirun(3, recovery ? std::vector<std::string>{"--enable-recovery"}
                                                 : std::vector<std::string>{}),
                              out, o),
                        dir / "log");
  signal_rank_after(out, 3, sig);
  ASSERT_EQ(finish(c), 0) << slurp(c.err);
  std::map<Key, int> count;
  const auto all = records(out, &count);
  EXPECT_EQ(all.size(), 20u);
  for (const auto& [k, n] : count) EXPECT_EQ(n, 1);
  for (const auto& [k, r] : all) EXPECT_EQ(r["status"], "budget_exhausted");
  std::ifstream ev(out / "events.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(ev, line));
  const nlohmann::json e = nlohmann::json::parse(line);
  EXPECT_EQ(e["event"], "rank lost");
  EXPECT_EQ(e["rank"], 1);
  if (e.contains("scenario")) {  // rank 1 was mid-run (almost always)
    EXPECT_EQ(e["requeued"], true);
  }
  EXPECT_FALSE(std::getline(ev, line));
  EXPECT_NE(slurp(out / "summary.md").find("1 ranks were lost"), std::string::npos);
  EXPECT_TRUE(rank_pids(out, 1).empty());  // nothing left running
  if (sig == SIGSTOP) {
    // Continued at the end, it finalizes with the others: no MPI_Abort.
    EXPECT_NE(slurp(c.err).find("rank 1 (lost) answered again"), std::string::npos) << slurp(c.err);
    EXPECT_EQ(slurp(c.err).find("MPI_ABORT"), std::string::npos) << slurp(c.err);
  }
}

INSTANTIATE_TEST_SUITE_P(HangOrDeath, MpiLostRank,
                         ::testing::Values(std::make_tuple(false, SIGSTOP), std::make_tuple(true, SIGSTOP),
                                           std::make_tuple(true, SIGKILL)));
