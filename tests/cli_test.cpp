// The armplan command end to end: a solve writes both files with the fields
// of the issue, verify reproduces them, and every bad input gives one error
// line, a non-zero exit and no output files.
#include <gtest/gtest.h>

#include "armplan/io/scenario_yaml.hpp"
#include "armplan/trajectory/scenario.hpp"

#include "cli_util.hpp"
#include "test_util.hpp"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using armplan::testing_util::slurp;

using namespace armplan::testing_util;

TEST(Cli, SolveWritesSolutionAndTrajectory) {
  const fs::path out = fresh("solve");
  const CmdRun r = run_armplan("solve --scenario paper-free --solver ga --seed 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(out / "solution.json"));
  EXPECT_EQ(j["scenario"], "paper-free");
  EXPECT_EQ(j["solver"], "ga");
  EXPECT_EQ(j["seed"], 1);
  ASSERT_EQ(j["x"].size(), 9u);
  for (const char* k : {"fitness", "f_ot", "f_q", "f_c", "t_T", "collision"})
    EXPECT_TRUE(j["metrics"].contains(k)) << k;
  for (const char* k : {"samples", "peak_torque_ratio", "min_clearance", "feasible"})
    EXPECT_TRUE(j["verification"].contains(k)) << k;
  EXPECT_EQ(j["evaluations"]["fitness"], 16200);
  EXPECT_EQ(j["evaluations"]["gradient"], 0);
  EXPECT_EQ(j["calls"]["fitness"], 16200);
  EXPECT_EQ(j["calls"]["total"], 16200);
  // History: the improvements, each at its call; the GA is elitist, so the
  // last one is the answer's fitness.
  const auto& h = j["history"];
  ASSERT_FALSE(h.empty());
  for (size_t k = 1; k < h.size(); ++k) {
    EXPECT_GT(h[k]["evaluations"].get<long>(), h[k - 1]["evaluations"].get<long>());
    EXPECT_LT(h[k]["best"].get<double>(), h[k - 1]["best"].get<double>());
  }
  EXPECT_LE(h.back()["evaluations"].get<long>(), 16200);
  EXPECT_EQ(h.back()["best"].get<double>(), j["metrics"]["fitness"].get<double>());
  EXPECT_EQ(j["params"]["population"], "200");
  EXPECT_TRUE(j["wall_time_s"].is_number());
  EXPECT_TRUE(j["cpu_time_s"].is_number());
  // f = 1 f_ot + 2 f_q + 2 f_c + 1 t_T (no obstacle)
  const auto& m = j["metrics"];
  EXPECT_NEAR(m["fitness"].get<double>(),
              m["f_ot"].get<double>() + 2 * m["f_q"].get<double>() + 2 * m["f_c"].get<double>() +
                  m["t_T"].get<double>(),
              1e-9);
  // trajectory.csv: header and one row per verification sample
  std::ifstream csv(out / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3,tau1,tau2,tau3,x,y");
  int rows = 0;
  std::string line, last;
  while (std::getline(csv, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, j["verification"]["samples"].get<int>());
  // the last row is the goal (-2, 0) at t = t_T
  std::vector<double> v;
  std::stringstream ls(last);
  for (std::string cell; std::getline(ls, cell, ',');) v.push_back(std::stod(cell));
  ASSERT_EQ(v.size(), 15u);
  EXPECT_NEAR(v[0], m["t_T"].get<double>(), 1e-8);
  EXPECT_NEAR(v[13], -2.0, 1e-8);
  EXPECT_NEAR(v[14], 0.0, 1e-8);
  EXPECT_NE(r.out.find("feasible"), std::string::npos);

  const CmdRun ver = run_armplan("verify " + (out / "solution.json").string());
  EXPECT_EQ(ver.code, j["verification"]["feasible"].get<bool>() ? 0 : 3) << ver.err;
  EXPECT_NE(ver.out.find("(matches)"), std::string::npos) << ver.out;
}

// What armplan writes it reads back: a solution of every solver family on
// every kind of scenario (the paper's, a suite instance of each family, a
// file, a two-link arm) is read by `verify`, which recomputes every field
// and agrees: exit 0 where solve found the result feasible (exit 0), 3 where
// it did not (exit 4); never 5 (a difference) or 2 (unreadable).
TEST(Cli, EverySolutionReadsBackAndVerifies) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"paper-free", "ga"},
      {"paper-obstacle", "ga>ipopt"},
      {"via/m3-obstacle/1", "nlopt:LN_COBYLA"},
      {"arms/n5/1", "pagmo:cmaes"},
      {"obstacles/k3/4", "ga>nlopt:LD_SLSQP"},
      {"payload/x3/4", "random"},
      {std::string(ARMPLAN_SOURCE_DIR) + "/scenarios/two-link.yaml", "ceres:lbfgs"},
      {"via/m1-free/2", "pagmo:de"},
  };
  int feasible = 0, infeasible = 0;
  for (size_t k = 0; k < cases.size(); ++k) {
    const auto& [scenario, solver] = cases[k];
    const fs::path out = fresh("readback-" + std::to_string(k));
    const CmdRun r = run_armplan("solve --scenario " + scenario + " --solver '" + solver +
                                 "' --budget 400 --out " + out.string());
    ASSERT_TRUE(r.code == 0 || r.code == 4) << scenario << " " << solver << ": " << r.err;
    const CmdRun v = run_armplan("verify " + (out / "solution.json").string());
    EXPECT_EQ(v.code, r.code == 0 ? 0 : 3) << scenario << " " << solver << ": " << v.out << v.err;
    EXPECT_NE(v.out.find("(matches)"), std::string::npos) << v.out;
    (r.code == 0 ? feasible : infeasible)++;
  }
  EXPECT_GT(feasible, 0);
}

TEST(Cli, SameSeedSameFile) {
  const fs::path a = fresh("a"), b = fresh("b");
  ASSERT_EQ(run_armplan("solve --scenario paper-obstacle --seed 7 --budget 2000 --threads 1 --out " + a.string()).code, 0);
  ASSERT_EQ(run_armplan("solve --scenario paper-obstacle --seed 7 --budget 2000 --threads 2 --out " + b.string()).code, 0);
  auto ja = nlohmann::json::parse(slurp(a / "solution.json"));
  auto jb = nlohmann::json::parse(slurp(b / "solution.json"));
  EXPECT_EQ(ja["x"], jb["x"]);
  EXPECT_EQ(slurp(a / "trajectory.csv"), slurp(b / "trajectory.csv"));
}

TEST(Cli, BadInputs) {
  const fs::path out = fresh("bad");
  expect_clean_error(run_armplan("solve --scenario nope --out " + out.string()), "'nope'", out);
  expect_clean_error(run_armplan("solve --solver nope --out " + out.string()), "unknown solver 'nope'", out);
  expect_clean_error(run_armplan("solve --scenario /nonexistent/s.yaml --out " + out.string()),
                     "/nonexistent/s.yaml", out);
  const fs::path yaml = fresh("bad.yaml");
  std::ofstream(yaml) << "name: [unclosed\n";
  expect_clean_error(run_armplan("solve --scenario " + yaml.string() + " --out " + out.string()),
                     "malformed YAML", out);
  std::ofstream(yaml) << "name: x\nrobot: {lengths: [1, -1], masses: [1, 1], torque_limits: [1, 1]}\n"
                         "start: {position: [1, 0], elbow: positive}\ngoal: {position: [0, 1], elbow: positive}\n";
  expect_clean_error(run_armplan("solve --scenario " + yaml.string() + " --out " + out.string()),
                     "robot.lengths[1]", out);
  expect_clean_error(run_armplan("solve --budget 0 --out " + out.string()), "--budget", out);
  // Integers through the one strict parser: no wrap, no fractions.
  expect_clean_error(run_armplan("solve --budget 9223372036854775808 --out " + out.string()),
                     "--budget: '9223372036854775808': expected a whole number in [1, 1000000000000]", out);
  expect_clean_error(run_armplan("solve --budget 1.5 --out " + out.string()), "--budget: '1.5'", out);
  expect_clean_error(run_armplan("solve --seed 18446744073709551616 --out " + out.string()), "--seed", out);
  expect_clean_error(run_armplan("solve --seed 4294967297 --out " + out.string()),
                     "--seed: '4294967297': expected a whole number in [0, 4294967295]", out);
  expect_clean_error(run_armplan("solve --threads 0 --out " + out.string()), "--threads", out);
  // An --out below a regular file cannot be created.
  const fs::path file = fresh("plain-file");
  std::ofstream(file) << "x";
  expect_clean_error(run_armplan("solve --out " + (file / "sub").string()), "--out", file / "sub");
  expect_clean_error(run_armplan("solve --solver \"ga>nope\" --out " + out.string()), "unknown solver 'nope'", out);
  // verify of a missing or broken file
  expect_clean_error(run_armplan("verify /nonexistent/solution.json"), "does not exist or is not a file", out);
  std::ofstream(yaml) << "{not json";
  expect_clean_error(run_armplan("verify " + yaml.string()), "not valid JSON", out);
}

// Solver parameters are checked before any work: exit 2, one line naming the
// solver, key and value, no files.
TEST(Cli, BadParameters) {
  const fs::path out = fresh("badparam");
  auto bad = [&](const std::string& args, const std::string& needle) {
    const CmdRun r = run_armplan("solve --budget 500 " + args + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    expect_clean_error(r, needle, out);
  };
  bad("--param populaton=100", "solver 'ga': parameter populaton=100: unknown parameter (valid: population,");
  bad("--param population=100 --param nonsense=zzz", "parameter nonsense=zzz: unknown parameter");
  bad("--param population=4294967298", "parameter population=4294967298: expected a whole number in [2, 1000000]");
  bad("--param pm=0.1.2", "parameter pm=0.1.2: expected a number in [0, 1]");
  bad("--param pm=nan", "parameter pm=nan: expected a number");
  bad("--param pm=0.1 --param pm=0.2", "'pm' is given twice");
  bad("--solver \"ga>pagmo:de\" --param population=100",
      "ambiguous in 'ga>pagmo:de': declared by ga and pagmo:de");
  bad("--solver \"ga>ipopt\" --param ipopt.tol=-1", "solver 'ipopt': parameter tol=-1: expected a number in");
  bad("--solver \"ga>ipopt\" --param ipopt.mu_strategy=fast", "expected one of: monotone, adaptive");
  bad("--solver ceres:lbfgs --param mu_max=1.7976931348623157e308", "parameter mu_max=1.7976931348623157e308");
}

// Scoped parameters reach only their stage: solution.json's stage records.
TEST(Cli, ScopedParametersInStageRecords) {
  const fs::path out = fresh("scoped");
  const CmdRun r = run_armplan(
      "solve --solver \"ga>ipopt\" --budget 3000 --param ga.population=50 --param ipopt.tol=1e-9 "
      "--param pm=0.1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(out / "solution.json"));
  ASSERT_EQ(j["stages"].size(), 2u);
  const auto& ga = j["stages"][0]["params"];
  const auto& ip = j["stages"][1]["params"];
  EXPECT_EQ(ga["population"], "50");
  EXPECT_EQ(ga["pm"], "0.1");  // unscoped, declared only by the GA
  EXPECT_EQ(ga["pc"], "0.8");  // the default
  EXPECT_FALSE(ga.contains("tol"));
  EXPECT_EQ(ip["tol"], "1e-9");  // as given
  EXPECT_FALSE(ip.contains("population"));
  EXPECT_FALSE(ip.contains("pm"));
  // 90% of 3000 for the GA: 50 + 53 x 50 = 2700 calls, population 50.
  EXPECT_EQ(j["stages"][0]["calls"]["fitness"], 2700);
}

TEST(Cli, ListNamesScenariosSolversAndParameters) {
  const CmdRun r = run_armplan("list");
  EXPECT_EQ(r.code, 0);
  // Each solver and scenario on a line of its own, name first.
  for (const char* name : {"paper-free", "paper-obstacle", "ga", "random", "ipopt", "pagmo:cmaes",
                           "nlopt:LD_SLSQP", "ceres:lbfgs"})
    EXPECT_NE(r.out.find("\n  " + std::string(name) + " "), std::string::npos) << name;
  for (const char* n : {"population (a whole number in [2, 1000000], default 200)",
                        "mu_strategy (one of: monotone, adaptive, default monotone)",
                        "option.NAME (text)"})
    EXPECT_NE(r.out.find(n), std::string::npos) << n;
}

TEST(Cli, SolvePlotWithRelativeOutAndPlotWithoutGnuplot) {
  const fs::path base = fresh("plotbase");
  fs::create_directories(base);
  const std::string cd = "cd " + base.string() + " && ";
  CmdRun r = run_armplan_in(cd, "solve --scenario paper-obstacle --budget 800 --plot --out rel");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"solution.json", "trajectory.csv", "path.svg", "path.png", "torques.png", "arm.gif"})
    EXPECT_GT(fs::file_size(base / "rel" / f), 0u) << f;
  // Without gnuplot on the PATH: data and scripts, a notice, exit 0.
  const fs::path out = base / "nognuplot";
  r = run_armplan_in("env PATH=/nonexistent ", "plot " + (base / "rel" / "solution.json").string() +
                                                " --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("gnuplot not found"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "path.gp"));
  EXPECT_TRUE(fs::exists(out / "motion.dat"));
  EXPECT_FALSE(fs::exists(out / "path.svg"));
  // A bad path: one error line.
  r = run_armplan("plot /nonexistent/thing");
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

// The problem suite from the command line: `suite show` prints YAML that
// `solve --scenario` takes unchanged and that solves to the very same
// trajectory as the id; a bench over the suite runs every instance of the
// shipped suite file.
TEST(Cli, ProblemSuite) {
  const fs::path dir = fresh("suite");
  fs::create_directories(dir);
  const CmdRun show = run_armplan("suite show via/m2-obstacle/3");
  ASSERT_EQ(show.code, 0) << show.err;
  std::ofstream(dir / "instance.yaml") << show.out;
  ASSERT_EQ(run_armplan("solve --scenario " + (dir / "instance.yaml").string() +
                        " --budget 800 --seed 3 --out " + (dir / "a").string()).code, 0);
  ASSERT_EQ(run_armplan("solve --scenario via/m2-obstacle/3 --budget 800 --seed 3 --out " +
                        (dir / "b").string()).code, 0);
  const auto a = nlohmann::json::parse(slurp(dir / "a" / "solution.json"));
  const auto b = nlohmann::json::parse(slurp(dir / "b" / "solution.json"));
  EXPECT_EQ(a["x"].size(), 16u);
  EXPECT_EQ(a["x"], b["x"]);
  EXPECT_EQ(a["metrics"], b["metrics"]);

  const CmdRun bench = run_armplan("bench --problem-suite armplan-v1 --solvers random --seeds 1 "
                                   "--budget 50 --jobs 2 --out " + (dir / "bench").string());
  ASSERT_EQ(bench.code, 0) << bench.err;
  std::set<std::string> ran;
  std::ifstream runs(dir / "bench" / "runs.jsonl");
  for (std::string line; std::getline(runs, line);) ran.insert(nlohmann::json::parse(line)["scenario"]);
  std::set<std::string> listed;
  std::ifstream file(std::string(ARMPLAN_SOURCE_DIR) + "/suites/armplan-v1.yaml");
  for (std::string line; std::getline(file, line);) {
    const size_t at = line.find("{id: ");
    if (at != std::string::npos) listed.insert(line.substr(at + 5, line.find(',', at) - at - 5));
  }
  EXPECT_EQ(listed.size(), 82u);
  EXPECT_EQ(ran, listed);
  expect_clean_error(run_armplan("bench --solver-set nope --out " + (dir / "x").string()),
                     "--solver-set: unknown set 'nope'", dir / "x");
  expect_clean_error(run_armplan("suite show obstacles/k9/1"), "unknown suite instance 'obstacles/k9/1'",
                     dir / "y");
}

// A result that fails verification (continuous time): the files are written,
// the exit status is 4 (README), one line on stderr says why. Torque limits
// of 0.01 Nm cannot hold the paper's arm against gravity, so no trajectory
// can pass.
TEST(Cli, SolveExitStatusWhenTheResultFailsVerification) {
  const fs::path dir = fresh("weak");
  fs::create_directories(dir);
  std::string yaml = slurp(fs::path(ARMPLAN_SOURCE_DIR) / "scenarios" / "paper-free.yaml");
  const std::string from = "torque_limits: [45, 20, 5]";
  ASSERT_NE(yaml.find(from), std::string::npos);
  yaml.replace(yaml.find(from), from.size(), "torque_limits: [0.01, 0.01, 0.01]");
  {
    std::ofstream f(dir / "weak.yaml");
    f << yaml;
  }
  const CmdRun r = run_armplan("solve --scenario " + (dir / "weak.yaml").string() +
                               " --solver random --budget 50 --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("fails verification"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "solution.json"));
  EXPECT_TRUE(fs::exists(dir / "out" / "trajectory.csv"));
  const auto j = nlohmann::json::parse(slurp(dir / "out" / "solution.json"));
  EXPECT_FALSE(j.at("verification").at("feasible").get<bool>());
}

// verify re-checks every stored field: a tampered metric,
// a tampered verdict, a gene out of its bounds and a gene moved into a
// collision disagree (exit 5, each difference named); a metric of the wrong
// type is malformed (exit 2, one line naming the field); the untouched file
// agrees (exit 0 or 3 by its verdict).
TEST(Cli, VerifyRecomputesEveryField) {
  const fs::path dir = fresh("verify");
  const CmdRun s = run_armplan("solve --scenario paper-obstacle --solver ga --budget 2000 --out " +
                               (dir / "ok").string());
  ASSERT_EQ(s.code, 0) << s.err;
  const nlohmann::json orig = nlohmann::json::parse(slurp(dir / "ok" / "solution.json"));
  auto write = [&](const std::string& name, const nlohmann::json& j) {
    const fs::path p = dir / (name + ".json");
    std::ofstream f(p);
    f << j.dump(2);
    return p.string();
  };
  EXPECT_EQ(run_armplan("verify " + (dir / "ok" / "solution.json").string()).code, 0);

  nlohmann::json j = orig;
  j["metrics"]["f_q"] = orig["metrics"]["f_q"].get<double>() * 1.001;
  CmdRun r = run_armplan("verify " + write("fq", j));
  EXPECT_EQ(r.code, 5) << r.out << r.err;
  EXPECT_NE(r.out.find("DIFFERS   metrics.f_q: stored"), std::string::npos) << r.out;

  j = orig;
  j["verification"]["feasible"] = false;
  r = run_armplan("verify " + write("feasible", j));
  EXPECT_EQ(r.code, 5);
  EXPECT_NE(r.out.find("DIFFERS   verification.feasible: stored false, recomputed true"), std::string::npos) << r.out;

  j = orig;
  j["x"][7] = 9.0;  // t1 above its bound of 8
  r = run_armplan("verify " + write("bounds", j));
  EXPECT_EQ(r.code, 5);
  EXPECT_NE(r.out.find("x: gene 8 (t1) = 9 is outside its bounds [0.10000000000000001, 8]"), std::string::npos) << r.out;

  // The last joint's goal angle moved far: the fitness changes (recomputed
  // and compared, not only printed).
  j = orig;
  j["x"][2] = orig["x"][2].get<double>() + 1.0;
  r = run_armplan("verify " + write("moved", j));
  EXPECT_EQ(r.code, 5);
  EXPECT_NE(r.out.find("DIFFERS   metrics.fitness"), std::string::npos) << r.out;

  j = orig;
  j["metrics"]["fitness"] = "17.5";
  r = run_armplan("verify " + write("type", j));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("field 'metrics.fitness': expected a number or null"), std::string::npos) << r.err;

  j = orig;
  j["verification"].erase("min_clearance");
  r = run_armplan("verify " + write("missing", j));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("field 'verification.min_clearance': missing"), std::string::npos) << r.err;

  // A number too large for a double (JSON's grammar allows it): a gene, a
  // stored metric. Unreadable (nlohmann refuses it), not a difference.
  for (const std::string field : {"x", "fitness"}) {
    j = orig;
    if (field == "x") j["x"][0] = 12345.678; else j["metrics"]["fitness"] = 12345.678;
    std::string text = j.dump();
    text.replace(text.find("12345.678"), 9, "1e999");
    const fs::path p = fresh("overflow-" + field + ".json");
    std::ofstream(p) << text;
    r = run_armplan("verify " + p.string());
    EXPECT_EQ(r.code, 2) << field;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("not valid JSON ([json.exception.out_of_range.406] number overflow "
                         "parsing '1e999')"), std::string::npos) << r.err;
  }
}

// verify re-derives the scenario: a solution made on paper-obstacle with its
// torque limits x 10 (a file), its id set to the built-in's, agrees with
// itself (its stored values are its own definition's) and would pass
// against the definition it embeds; against the built-in it names it is
// refused (exit 6, the field and both values). A file scenario is compared
// with --scenario FILE when given (exit 6 against the paper's file); without
// it verify says it checked the embedded definition only.
TEST(Cli, VerifyComparesTheEmbeddedDefinitionWithItsSource) {
  const fs::path dir = fresh("verify-source");
  const CmdRun s = run_armplan("solve --scenario paper-obstacle --solver random --budget 30 --out " +
                               (dir / "bad").string());
  ASSERT_TRUE(s.code == 0 || s.code == 4) << s.out << s.err;
  // The edited file: the solver's own writer on the edited scenario, with
  // the original scenario id: what a hand edit plus recomputation gives.
  const fs::path edited_yaml = dir / "edited.yaml";
  {
    armplan::Scenario e = *armplan::builtin_scenario("paper-obstacle");
    for (double& t : e.robot.torque_limits) t *= 10;
    std::ofstream(edited_yaml) << armplan::scenario_to_yaml(e);
  }
  const nlohmann::json orig = nlohmann::json::parse(slurp(dir / "bad" / "solution.json"));
  const CmdRun again = run_armplan("solve --scenario " + edited_yaml.string() +
                                   " --solver random --budget 30 --out " + (dir / "edited").string());
  nlohmann::json j = nlohmann::json::parse(slurp(dir / "edited" / "solution.json"));
  j["scenario"] = orig["scenario"];
  std::ofstream(dir / "tampered.json") << j.dump(2);
  // Against the embedded definition alone it would pass (exit 0): the file
  // agrees with itself.
  const CmdRun self = run_armplan("verify " + (dir / "edited" / "solution.json").string());
  EXPECT_EQ(self.code, 0) << self.out << self.err;
  EXPECT_NE(self.out.find("checked against the definition embedded in the file only"),
            std::string::npos) << self.out;
  const CmdRun r = run_armplan("verify " + (dir / "tampered.json").string());
  EXPECT_EQ(r.code, 6) << r.out << r.err;
  EXPECT_NE(r.out.find("DEFINITION robot.torque_limits: [450, 200, 50] -> [45, 20, 5]"),
            std::string::npos) << r.out;
  const CmdRun f = run_armplan("verify " + (dir / "edited" / "solution.json").string() +
                               " --scenario " + std::string(ARMPLAN_SOURCE_DIR) +
                               "/scenarios/paper-obstacle.yaml");
  EXPECT_EQ(f.code, 6) << f.out << f.err;
  EXPECT_NE(f.out.find("DEFINITION robot.torque_limits: [450, 200, 50] -> [45, 20, 5]"),
            std::string::npos) << f.out;
  const CmdRun ok = run_armplan("verify " + (dir / "bad" / "solution.json").string());
  EXPECT_EQ(ok.code, s.code == 0 ? 0 : 3) << ok.out << ok.err;
  EXPECT_NE(ok.out.find("the embedded definition is the built-in scenario 'paper-obstacle''s"),
            std::string::npos) << ok.out;
}

// A full disk under solve (its first file's temporary is /dev/full): one
// error line naming the file and the reason, exit 2, nothing on stdout, no
// file renamed into place and no temporary left.
TEST(Cli, SolveOnAFullDisk) {
  const fs::path out = fresh("full");
  fs::create_directories(out);
  fs::create_symlink("/dev/full", out / ".solution.json.tmp");
  const CmdRun r = run_armplan("solve --scenario paper-free --solver random --budget 5 --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "armplan: error: --out '" + out.string() +
                       "': cannot write solution.json (No space left on device)\n");
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(fs::is_empty(out)) << "left in " << out;
}

// Read-only outputs, as a user without write permission sees them (root
// bypasses permissions: as root the test runs armplan as nobody through
// setpriv, from a copy of the binary that nobody can execute). solve into a
// read-only folder and under a read-only parent, bench into a read-only
// folder, a resumed bench whose runs.jsonl is read-only: each one error line
// naming the folder or file, exit 2, and nothing written or changed.
TEST(Cli, ReadOnlyOutputs) {
  const fs::path dir = fresh("readonly");
  fs::create_directories(dir);
  std::string prefix;
  fs::path exe = ARMPLAN_EXE;
  if (::geteuid() == 0) {
    if (std::system("setpriv --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "no setpriv";
    fs::permissions(dir.parent_path(), fs::perms::all);  // nobody must reach dir
    fs::permissions(dir, fs::perms::all);
    exe = dir / "armplan";
    fs::copy_file(ARMPLAN_EXE, exe);
    fs::permissions(exe, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                             fs::perms::others_read | fs::perms::others_exec);
    prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
  }
  auto run = [&](const std::string& args) {
    const fs::path o = dir / "stdout", e = dir / "stderr";
    const int st = std::system((prefix + exe.string() + " " + args + " >" + o.string() + " 2>" +
                                e.string()).c_str());
    return CmdRun{WEXITSTATUS(st), slurp(o), slurp(e)};
  };
  const auto rx = fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                  fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec;
  const fs::path ro = dir / "ro";
  fs::create_directories(ro);
  fs::permissions(ro, rx);

  CmdRun r = run("solve --scenario paper-free --solver random --budget 5 --out " + ro.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "armplan: error: --out '" + ro.string() + "': the folder is not writable\n");
  r = run("solve --scenario paper-free --solver random --budget 5 --out " + (ro / "new").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "armplan: error: --out '" + (ro / "new").string() +
                       "': cannot create the folder (Permission denied)\n");
  r = run("bench --scenarios paper-free --solvers random --seeds 1 --budget 5 --out " + ro.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "armplan: error: --out '" + ro.string() + "': the folder is not writable\n");
  EXPECT_TRUE(fs::is_empty(ro));

  // A bench, then its runs.jsonl made read-only and the bench resumed with
  // one more seed: refused before any run, the file as it was.
  const fs::path b = dir / "b";
  fs::create_directories(b);
  fs::permissions(b, fs::perms::all);
  r = run("bench --scenarios paper-free --solvers random --seeds 1 --budget 5 --out " + (b / "x").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path runs = b / "x" / "runs.jsonl";
  const std::string before = slurp(runs);
  fs::permissions(runs, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  r = run("bench --scenarios paper-free --solvers random --seeds 2 --budget 5 --resume --out " +
          (b / "x").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "armplan: error: " + runs.string() + ": cannot be opened for appending\n");
  EXPECT_EQ(slurp(runs), before);
  fs::permissions(ro, fs::perms::all);
}

// The catalogue of bad inputs (tests/bad-inputs/README.md): every case gives
// exactly its one line, its exit status, nothing on stdout and no output.
