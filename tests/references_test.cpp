// Reference values checked on load and improved only by verified runs, the
// suite's shipped references, and the IOHprofiler export read back.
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

// References: re-checked on load (the stored fitness must be the
// re-evaluated one and the point must pass verification), improved only by a
// verified, strictly better run; a bench takes f_ref from them.
TEST(References, CheckedOnLoadImprovedByVerifiedRuns) {
  const fs::path dir = fresh("refs");
  fs::create_directories(dir);
  const std::string path = (dir / "refs.json").string();
  // No file: an error, unless the caller is to make it (--update-references).
  EXPECT_THROW(load_references(path), InputError);
  EXPECT_TRUE(load_references(path, true).empty());
  // A verified point: ga>ipopt on paper/free.
  Config c = bench_config((dir / "bench"), {"paper/free"}, {"ga>ipopt"}, 1, 4000);
  c.references = path;
  c.update_references = true;
  std::ostringstream sink;
  run(c, sink);
  References refs = load_references(path);
  ASSERT_EQ(refs.size(), 1u);
  const RunRecord run1 = read_runs(c.out + "/runs.jsonl").at(0);
  ASSERT_TRUE(run1.feasible);
  EXPECT_EQ(refs.at("paper/free").fitness, run1.fitness);
  EXPECT_EQ(refs.at("paper/free").x, run1.x);
  EXPECT_EQ(refs.at("paper/free").solver, "ga>ipopt");
  const auto summary = nlohmann::json::parse(slurp(fs::path(c.out) / "summary.json"));
  EXPECT_EQ(summary["scenarios"][0]["f_ref_from"], "references");
  EXPECT_EQ(summary["scenarios"][0]["f_ref"], run1.fitness);

  // Improvement: only a verified run with a strictly lower fitness.
  RunRecord better = run1, unverified = run1, equal = run1;
  better.fitness -= 0.5;
  better.solver = "x";
  unverified.fitness -= 1.0;
  unverified.feasible = false;
  References copy = refs;
  EXPECT_EQ(improve_references(copy, {equal, unverified}), 0);
  EXPECT_EQ(copy.at("paper/free").fitness, run1.fitness);
  EXPECT_EQ(improve_references(copy, {unverified, better, equal}), 1);
  EXPECT_EQ(copy.at("paper/free").solver, "x");

  // Tampering is caught on load, naming the instance.
  auto tampered = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(slurp(path));
    edit(j);
    const std::string bad = (dir / "bad.json").string();
    std::ofstream(bad) << j.dump();
    try {
      load_references(bad);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(tampered([](nlohmann::json& j) { j["references"]["paper/free"]["fitness"] = 11.0; })
                .find("'paper/free': stored fitness 11.0000000000, re-evaluated"),
            std::string::npos);
  EXPECT_NE(tampered([](nlohmann::json& j) { j["references"]["paper/free"]["x"].erase(0); })
                .find("'paper/free': x has 8 genes, the instance 9"),
            std::string::npos);
  // A point that fails verification: every segment at the shortest time
  // (torques far over their limits) with its own fitness stored.
  const std::string msg = tampered([](nlohmann::json& j) {
    auto& x = j["references"]["paper/free"]["x"];
    x[7] = 0.1;
    x[8] = 0.1;
    const TrajectoryProblem p(*builtin_scenario("paper-free"));
    const auto v = x.get<std::vector<double>>();
    j["references"]["paper/free"]["fitness"] = p.criteria(v.data()).fitness;
  });
  EXPECT_NE(msg.find("fails verification (continuous time)"), std::string::npos) << msg;
  // A point outside the search bounds (t1 below its 0.1 s bound), its own
  // fitness stored: rejected, naming the gene.
  const std::string outside = tampered([](nlohmann::json& j) {
    auto& x = j["references"]["paper/free"]["x"];
    x[7] = 0.05;
    const TrajectoryProblem p(*builtin_scenario("paper-free"));
    const auto v = x.get<std::vector<double>>();
    j["references"]["paper/free"]["fitness"] = p.criteria(v.data()).fitness;
  });
  EXPECT_NE(outside.find("'paper/free': x: gene 8"), std::string::npos) << outside;
  // The same instance twice (the parser would keep the last one): rejected.
  {
    const std::string text = slurp(path);
    const size_t open = text.find("\"paper/free\"");
    ASSERT_NE(open, std::string::npos);
    const size_t close = text.find('}', open);
    const std::string entry = text.substr(open, close + 1 - open);
    const std::string twice = text.substr(0, open) + entry + ",\n" + entry + text.substr(close + 1);
    try {
      parse_references(twice, "twice.json");
      ADD_FAILURE() << "a duplicate instance was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'paper/free' appears twice"), std::string::npos)
          << e.what();
    }
  }
}

// The IOHprofiler export, read back by a reader written from the format's
// description (three-line meta-data per dimension, its header key = value
// pairs; raw-data blocks that start with a "function evaluation" separation
// line): minimization (`maximization = F`: without it IOHanalyzer assumes
// maximization), integer function ids with the family as funcName, every
// run with its instance number, evaluations and verified best-so-far values
// as in runs.jsonl, each block ending with the run's last evaluation, and a
// run whose answer fails verification at Inf.
TEST(IohExport, ReadBackAgreesWithTheRuns) {
  const fs::path dir = fresh("ioh");
  Config c = armplan::testing_util::bench_config((dir / "bench"), {"obstacles/k1/1", "arms/n2/1", "obstacles/k2/3"}, {"ga", "random"}, 2, 600);
  armplan::testing_util::run_quietly(c);
  const auto runs = read_runs(c.out + "/runs.jsonl");
  ASSERT_EQ(runs.size(), 12u);
  // The bench measured what a smooth-form call costs on each instance: a
  // call with derivatives costs more than one with values.
  const auto weights = nlohmann::json::parse(slurp(fs::path(c.out) / "cost_weights.json"));
  for (const std::string& s : c.scenarios) {
    EXPECT_GT(weights[s]["smooth_value"].get<double>(), 0) << s;
    EXPECT_GT(weights[s]["smooth_derivatives"].get<double>(), weights[s]["smooth_value"].get<double>()) << s;
  }
  const std::vector<std::string> files = write_ioh(c, runs, (dir / "ioh").string());
  EXPECT_FALSE(files.empty());

  struct Entry {
    std::string func, name, alg, dat, maximization;
    int dim = 0;
    std::vector<std::tuple<int, long, double>> runs;  // instance, #FE, best
  };
  auto parse_info = [](const fs::path& p) {
    std::vector<Entry> out;
    std::ifstream in(p);
    std::string l1, l2, l3;
    while (std::getline(in, l1) && std::getline(in, l2) && std::getline(in, l3)) {
      Entry e;
      std::stringstream kv(l1);
      for (std::string pair; std::getline(kv, pair, ',');) {
        const size_t eq = pair.find('=');
        std::string k = pair.substr(0, eq), v = pair.substr(eq + 1);
        auto trim = [](std::string s) {
          s.erase(0, s.find_first_not_of(" '"));
          s.erase(s.find_last_not_of(" '") + 1);
          return s;
        };
        k = trim(k);
        v = trim(v);
        if (k == "funcId") e.func = v;
        if (k == "funcName") e.name = v;
        if (k == "maximization") e.maximization = v;
        if (k == "DIM") e.dim = std::stoi(v);
        if (k == "algId") e.alg = v;
      }
      EXPECT_EQ(l2[0], '%');
      std::stringstream rest(l3);
      std::getline(rest, e.dat, ',');
      for (std::string item; std::getline(rest, item, ',');) {
        const size_t colon = item.find(':'), bar = item.find('|');
        e.runs.emplace_back(std::stoi(item.substr(0, colon)),
                            std::stol(item.substr(colon + 1, bar - colon - 1)),
                            std::stod(item.substr(bar + 1)));
      }
      out.push_back(e);
    }
    return out;
  };
  auto parse_dat = [](const fs::path& p) {
    std::vector<std::vector<std::pair<long, double>>> blocks;
    std::ifstream in(p);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("\"function evaluation\"", 0) == 0) {
        blocks.emplace_back();
        continue;
      }
      std::stringstream ss(line);
      long e;
      std::string v;
      ss >> e >> v;
      if (blocks.empty()) continue;  // a record before any separation line: not a run
      blocks.back().emplace_back(e, v == "Inf" ? INFINITY : std::stod(v));
    }
    return blocks;
  };

  // Expected: per solver, family, dimension, the runs in bench order; the
  // instance numbers by family and dimension in the configuration's order.
  const std::map<std::string, std::pair<std::string, int>> where = {
      {"obstacles/k1/1", {"obstacles", 1}}, {"arms/n2/1", {"arms", 1}}, {"obstacles/k2/3", {"obstacles", 2}}};
  int checked = 0;
  for (const std::string& solver : c.solvers) {
    for (const auto& [family, id] : {std::pair<std::string, std::string>{"obstacles", "1"},
                                     {"arms", "2"}}) {
      const auto entries =
          parse_info(dir / "ioh" / file_tag(solver) / ("IOHprofiler_f" + id + "_" + file_tag(family) + ".info"));
      ASSERT_EQ(entries.size(), 1u);  // one dimension each (9 and 6)
      const Entry& e = entries[0];
      EXPECT_EQ(e.func, id);  // unquoted: a number
      EXPECT_EQ(e.name, family);
      EXPECT_EQ(e.maximization, "F");
      EXPECT_EQ(e.alg, solver);
      EXPECT_EQ(e.dim, std::string(family) == "arms" ? 6 : 9);
      const auto blocks = parse_dat(dir / "ioh" / file_tag(solver) / e.dat);
      ASSERT_EQ(blocks.size(), e.runs.size());
      size_t k = 0;
      // The export lists runs in the configuration's order (scenario, seed).
      for (const RunRecord& r : select(c, runs)) {
        if (r.solver != solver || where.at(r.scenario).first != family) continue;
        ASSERT_LT(k, blocks.size());
        EXPECT_EQ(std::get<0>(e.runs[k]), where.at(r.scenario).second);
        EXPECT_EQ(std::get<1>(e.runs[k]), r.evaluations);
        // A run that never saw a finite fitness (random sampling among the
        // obstacles may) has no improvement: its block is its last
        // evaluation at Inf.
        // A run whose answer fails verification reaches nothing either.
        const double final_best =
            r.history.empty() || !r.feasible ? INFINITY : r.history.back().best;
        EXPECT_EQ(std::get<2>(e.runs[k]), final_best);
        // The block: the history's improvements, then the last evaluation.
        std::vector<std::pair<long, double>> expected;
        if (r.feasible)
          for (const HistoryPoint& h : r.history) expected.emplace_back(h.evaluations, h.best);
        if (expected.empty() || expected.back().first < r.evaluations)
          expected.emplace_back(r.evaluations, final_best);
        EXPECT_EQ(blocks[k], expected) << r.scenario << " " << r.solver << " " << r.seed;
        ++k;
        ++checked;
      }
      EXPECT_EQ(k, blocks.size());
    }
  }
  EXPECT_EQ(checked, 12);
}

// The shipped references of armplan-v1 re-check on load (every point
// re-evaluated and verified by load_references) and are what the issue's
// independent model says for the paper: 11.813 free; with the obstacle at
// least the 99-sample optimum 17.068 (the verified point keeps the limits
// between the samples too, a little above it). Every instance has one.
TEST(References, ShippedFileOfTheSuite) {
  const References refs =
      load_references(std::string(ARMPLAN_SOURCE_DIR) + "/suites/armplan-v1-references.json");
  EXPECT_EQ(refs.size(), 82u);
  for (const auto& [id, r] : refs) {
    EXPECT_TRUE(armplan::is_suite_instance(id)) << id;
    EXPECT_TRUE(std::isfinite(r.fitness)) << id;
    EXPECT_FALSE(r.solver.empty()) << id;
  }
  EXPECT_NEAR(refs.at("paper/free").fitness, 11.813, 1e-3);
  EXPECT_GE(refs.at("paper/obstacle").fitness, 17.068);
  EXPECT_LE(refs.at("paper/obstacle").fitness, 17.068 * 1.01);
}
