// A bench folder's records kept whole: a killed or resumed bench neither loses
// nor duplicates a run, a tampered or mismatched record is refused naming
// its line, a changed scenario definition is refused.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "bench_util.hpp"
#include "test_util.hpp"

#include <algorithm>
#include <iterator>
#include <chrono>
#include <functional>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <tuple>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/bench/ioh.hpp"
#include "armplan/bench/references.hpp"
#include "armplan/bench/tables.hpp"
#include "bench/writers.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "armplan/suite/suite.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"
#include "armplan/trajectory/scenario.hpp"

using namespace armplan;
using namespace armplan::bench;
namespace fs = std::filesystem;
using namespace armplan::testing_util;

// Kill a real bench after its first runs land, resume it, and check that
// every (scenario, solver, seed) is there exactly once.
TEST(BenchResume, KilledBenchNeitherLosesNorDuplicates) {
  const fs::path dir = fresh("resume");
  Config c = bench_config(dir, {"paper-free", "paper-obstacle"}, {"ga", "random"}, 4, 3000);
  c.jobs = 2;
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::ostringstream sink;
    try {
      run(c, sink);
    } catch (...) {
    }
    _exit(0);
  }
  // Wait until at least 2 runs are written, then kill it mid-flight. Only
  // lines that end in a newline count: a record being written is seen
  // partly (getline would count it, and read_runs rightly drops it).
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    std::ifstream in(dir / "runs.jsonl");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const long lines = std::count(text.begin(), text.end(), '\n');
    if (lines >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  const size_t before = read_runs((dir / "runs.jsonl").string()).size();
  EXPECT_GE(before, 2u);
  EXPECT_LT(before, 16u) << "the bench finished before it could be killed";

  // Without --resume the folder is refused.
  std::ostringstream sink;
  EXPECT_THROW(run(c, sink), InputError);
  c.resume = true;
  run(c, sink);
  const auto runs = read_runs((dir / "runs.jsonl").string());
  EXPECT_EQ(runs.size(), 16u);
  std::set<std::string> keys;
  for (const RunRecord& r : runs) keys.insert(r.scenario + r.solver + std::to_string(r.seed));
  EXPECT_EQ(keys.size(), 16u);
  // Runs are reproducible from (scenario, solver, seed): a fresh bench of
  // one of them gives the same fitness.
  Config one = c;
  one.resume = false;
  one.out = fresh("one").string();
  one.solvers = {"ga"};
  one.scenarios = {"paper-obstacle"};
  one.seeds = 2;
  run(one, sink);
  const auto again = read_runs(one.out + "/runs.jsonl");
  ASSERT_EQ(again.size(), 2u);
  int matched = 0;
  for (const RunRecord& a : again)
    for (const RunRecord& r : runs)
      if (r.scenario == a.scenario && r.solver == a.solver && r.seed == a.seed) {
        EXPECT_EQ(r.fitness, a.fitness);
        EXPECT_EQ(r.x, a.x);
        ++matched;
      }
  EXPECT_EQ(matched, 2);
}

// Nothing lost, nothing invented: a resumed runs.jsonl with a duplicated
// record and no final newline keeps the first record of each run, is
// repaired before the next append, and the tables count each run once.
TEST(BenchResume, DuplicatesAndAMissingNewline) {
  const fs::path dir = fresh("dedupe");
  Config c = bench_config(dir, {"paper-free"}, {"random"}, 1, 200);
  std::ostringstream sink;
  run(c, sink);
  const std::string one = armplan::testing_util::slurp(dir / "runs.jsonl");
  ASSERT_EQ(std::count(one.begin(), one.end(), '\n'), 1);
  RunRecord changed = read_runs((dir / "runs.jsonl").string())[0];
  changed.fitness += 1;  // a second record of the same run, different: must lose
  {
    std::ofstream f(dir / "runs.jsonl", std::ios::app);
    f << to_json(changed).dump();  // no final newline
  }
  c.seeds = 2;
  c.resume = true;
  std::ostringstream progress;
  run(c, progress);
  EXPECT_NE(progress.str().find("left out 1 duplicate records"), std::string::npos) << progress.str();
  const std::string text = armplan::testing_util::slurp(dir / "runs.jsonl");
  EXPECT_EQ(text.back(), '\n');
  const auto runs = read_runs((dir / "runs.jsonl").string());
  ASSERT_EQ(runs.size(), 2u);  // seed 1 once (the first record), seed 2
  EXPECT_EQ(runs[0].seed, 1u);
  EXPECT_NE(runs[0].fitness, changed.fitness);
  EXPECT_EQ(runs[1].seed, 2u);
  EXPECT_NE(armplan::testing_util::slurp(dir / "summary.md").find("| 2/2 |"), std::string::npos);
  // select() keeps the first record of a run whatever the file holds.
  std::vector<RunRecord> twice = runs;
  twice.push_back(changed);
  EXPECT_EQ(select(c, twice).size(), 2u);
}

// Every field of a record by type and range, the field and the line named;
// a record without CPU stamps or calls reads back as written.
TEST(BenchRecords, EveryBadFieldIsNamed) {
  const fs::path dir = fresh("bad-fields");
  const Config c = bench_config(dir, {"paper-free"}, {"random"}, 2, 200);
  run_quietly(c);
  const auto runs = read_runs((dir / "runs.jsonl").string());
  ASSERT_EQ(runs.size(), 2u);
  // A seed of 1.5 is not truncated to 1: the line is named.
  {
    nlohmann::json j = to_json(runs[0]);
    j["seed"] = 1.5;
    std::ofstream f(dir / "bad.jsonl");
    f << j.dump() << "\n" << to_json(runs[1]).dump() << "\n";
  }
  try {
    read_runs((dir / "bad.jsonl").string());
    ADD_FAILURE() << "a seed of 1.5 was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl: line 1 is not a run record (seed: not a whole number"),
              std::string::npos) << e.what();
  }
  // Every field by type and range, the field named (each line a record of
  // its own, then a valid last line: a bad line before the last is an error).
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> broken = {
      {[](nlohmann::json& j) { j["evaluations"] = 1e300; }, "evaluations: not a whole number"},
      {[](nlohmann::json& j) { j["budget"] = -5; }, "budget: out of range [0, 9223372036854775807]"},
      {[](nlohmann::json& j) { j["counts"]["fitness"] = 2.5; }, "counts.fitness: not a whole number"},
      {[](nlohmann::json& j) { j["calls"].erase("penalized"); }, "calls.penalized: missing"},
      {[](nlohmann::json& j) { j["wall_time_s"] = -1.0; }, "wall_time_s: out of range"},
      {[](nlohmann::json& j) { j["feasible"] = 1; }, "feasible: not true or false"},
      {[](nlohmann::json& j) { j["x"][2] = "0.5"; }, "x[2]: not a number"},
      {[](nlohmann::json& j) { j["history"][0] = {3}; }, "history[0]: not a list of 2, 6 or 7 values"},
      {[](nlohmann::json& j) {
         j["history"] = {{5, 1.0}, {4, 0.5}};
       }, "history[1][0]: calls go back"},
  };
  for (const auto& [edit, message] : broken) {
    nlohmann::json j = to_json(runs[0]);
    edit(j);
    {
      std::ofstream f(dir / "bad.jsonl");
      f << j.dump() << "\n" << to_json(runs[1]).dump() << "\n";
    }
    try {
      read_runs((dir / "bad.jsonl").string());
      ADD_FAILURE() << "read: " << message;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("line 1 is not a run record (" + message + ")"),
                std::string::npos) << e.what();
    }
  }
  // What to_json writes for a call without a CPU stamp (null) reads back as
  // no stamp, and an early two-value point reads as one without calls.
  {
    RunRecord r = runs[0];
    ASSERT_FALSE(r.history.empty());
    r.history[0].cpu_seconds = NAN;
    const RunRecord back = run_from_json(nlohmann::json::parse(to_json(r).dump()));
    EXPECT_TRUE(std::isnan(back.history[0].cpu_seconds));
    EXPECT_EQ(to_json(back).dump(), to_json(r).dump());
    nlohmann::json j = to_json(runs[0]);
    j["history"] = {{7, 2.5}};
    const RunRecord early = run_from_json(j);
    ASSERT_EQ(early.history.size(), 1u);
    EXPECT_EQ(early.history[0].evaluations, 7);
    EXPECT_EQ(early.history[0].best, 2.5);
    EXPECT_TRUE(std::isnan(early.history[0].cpu_seconds));
  }
}

// A bad cost weight or config.json is an error naming the file, which is
// left as it was; an output that cannot be written (its temporary's name
// taken, a full disk) names it and leaves nothing.
TEST(BenchFolder, BadWeightsOrConfigAndUnwritableOutputs) {
  const fs::path dir = fresh("bad-folder");
  Config c = bench_config(dir, {"paper-free"}, {"random"}, 1, 200);
  run_quietly(c);
  c.resume = true;  // each run below resumes the folder, and must refuse it
  std::ostringstream sink;
  // A cost weight of the wrong type or sign: named, not read as 0 or thrown
  // raw; the file is left as it was.
  {
    const std::string kept = armplan::testing_util::slurp(dir / "cost_weights.json");
    for (const std::string bad : {"\"x\"", "-1", "0"}) {
      nlohmann::json w = nlohmann::json::parse(kept);
      w["paper-free"]["smooth_value"] = nlohmann::json::parse(bad);
      std::ofstream(dir / "cost_weights.json") << w.dump();
      try {
        run(c, sink);
        ADD_FAILURE() << "a cost weight of " << bad << " was accepted";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("cost_weights.json: 'paper-free'.smooth_value: expected a "
                                             "positive number"), std::string::npos) << e.what();
      }
      EXPECT_EQ(armplan::testing_util::slurp(dir / "cost_weights.json"), w.dump());
    }
    std::ofstream(dir / "cost_weights.json") << kept;
  }
  // A garbage config.json beside runs: an error, not an overwrite.
  {
    std::ofstream f(dir / "config.json");
    f << "{ not json";
  }
  try {
    run(c, sink);
    ADD_FAILURE() << "a garbage config.json was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("config.json: not valid JSON"), std::string::npos) << e.what();
  }
  EXPECT_EQ(armplan::testing_util::slurp(dir / "config.json"), "{ not json");
  // An output that cannot be written: the error names it, no temporary left.
  const std::string pid = std::to_string(::getpid());
  fs::create_directories(dir / (".blocked.txt.tmp-" + pid) / "x");  // the temporary's name is taken
  try {
    write_atomic(dir / "blocked.txt", "text");
    ADD_FAILURE() << "the write did not fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write " + (dir / "blocked.txt").string()),
              std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "blocked.txt"));
  // A full disk (the temporary is /dev/full, whose writes fail with ENOSPC):
  // the error says so, nothing is renamed into place, the temporary is gone.
  fs::create_symlink("/dev/full", dir / (".full.txt.tmp-" + pid));
  try {
    write_atomic(dir / "full.txt", "text");
    ADD_FAILURE() << "a write to a full disk did not fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write " + (dir / "full.txt").string() +
                                         " (No space left on device)"),
              std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "full.txt"));
  EXPECT_FALSE(fs::is_symlink(dir / (".full.txt.tmp-" + pid)));
}

// Readers re-check what they show: a record whose fitness is edited to 1.0
// (x unchanged), or whose x lost a gene, is an error naming its line for the
// post-processing reader (report, plot, export), for --resume and for
// --update-references, which then writes no references file. The untouched
// folder reads as it is.
TEST(BenchReaders, ATamperedRecordIsAnErrorNamingItsLine) {
  const fs::path dir = fresh("tampered");
  Config c = bench_config((dir / "bench"), {"paper-free"}, {"ga"}, 2, 400);
  std::ostringstream sink;
  run(c, sink);
  EXPECT_EQ(open_bench(c.out).runs.size(), 2u);
  const fs::path runs = fs::path(c.out) / "runs.jsonl";
  const std::string original = slurp(runs);
  auto tamper = [&](const std::function<void(nlohmann::json&)>& edit) {
    std::istringstream in(original);
    std::string first, second;
    std::getline(in, first);
    std::getline(in, second);
    nlohmann::json j = nlohmann::json::parse(second);
    edit(j);
    std::ofstream(runs) << first << "\n" << j.dump() << "\n";
  };
  auto error_of = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  tamper([](nlohmann::json& j) { j["fitness"] = 1.0; });
  std::string e = error_of([&] { open_bench(c.out); });
  EXPECT_NE(e.find("runs.jsonl: line 2 (paper-free, ga, seed "), std::string::npos) << e;
  EXPECT_NE(e.find("): stored fitness 1, re-evaluated"), std::string::npos) << e;
  Config resume = c;
  resume.resume = true;
  resume.references = (dir / "refs.json").string();
  resume.update_references = true;
  e = error_of([&] { run(resume, sink); });
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir / "refs.json"));
  tamper([](nlohmann::json& j) { j["x"].erase(0); });
  e = error_of([&] { open_bench(c.out); });
  EXPECT_NE(e.find("line 2 (paper-free, ga, seed "), std::string::npos) << e;
  EXPECT_NE(e.find("): x has 8 genes, the scenario 9"), std::string::npos) << e;
}

// --resume is keyed by the definition: every record carries the fingerprint
// of its scenario's canonical definition; after the scenario file is edited
// (torque limits x 10), a resume is refused, naming the field that changed
// and its two values, and nothing is run.
TEST(BenchResume, AChangedScenarioDefinitionIsRefused) {
  const fs::path dir = fresh("definition");
  fs::create_directories(dir);
  const fs::path file = dir / "arm.yaml";
  Scenario s = *builtin_scenario("paper-free");
  std::ofstream(file) << scenario_to_yaml(s);
  Config c = bench_config((dir / "bench"), {file.string()}, {"random"}, 1, 100);
  std::ostringstream sink;
  run(c, sink);
  const RunRecord r = read_runs(c.out + "/runs.jsonl").at(0);
  EXPECT_EQ(r.definition, definition_fingerprint(s));
  for (double& t : s.robot.torque_limits) t *= 10;
  std::ofstream(file) << scenario_to_yaml(s);
  c.seeds = 2;
  c.resume = true;
  try {
    run(c, sink);
    ADD_FAILURE() << "resumed on a changed definition";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.torque_limits: [45, 20, 5] -> [450, 200, 50]"),
              std::string::npos) << e.what();
  }
  EXPECT_EQ(read_runs(c.out + "/runs.jsonl").size(), 1u);
  // A record with no fingerprint (written before records had one, its
  // history not verified): not continued either.
  {
    nlohmann::json j = to_json(r);
    j.erase("definition");
    std::ofstream(c.out + "/runs.jsonl") << j.dump() << "\n";
  }
  std::ofstream(file) << scenario_to_yaml(*builtin_scenario("paper-free"));
  EXPECT_THROW(run(c, sink), InputError);
  EXPECT_EQ(read_runs(c.out + "/runs.jsonl").size(), 1u);
}

// The fields in which two canonical definitions differ, by key path
// (hand-written YAML: a nested list of maps, a field only one has).
TEST(Definitions, ChangesNameTheFieldPaths) {
  const std::string a =
      "name: x\nrobot:\n  lengths: [1, 1]\nobstacles:\n  - center: [0, 1]\n    radius: 0.3\n"
      "  - center: [1, 1]\n    radius: 0.2\n";
  const std::string b =
      "name: x\nrobot:\n  lengths: [1, 2]\nobstacles:\n  - center: [0, 1]\n    radius: 0.3\n"
      "  - center: [1, 1]\n    radius: 0.25\nvia_points: 2\n";
  const std::vector<std::string> expected{"robot.lengths: [1, 1] -> [1, 2]",
                                          "obstacles.2.radius: 0.2 -> 0.25",
                                          "via_points: (none) -> 2"};
  EXPECT_EQ(definition_changes(a, b), expected);
  EXPECT_TRUE(definition_changes(a, a).empty());
}
