// Figures: every file is produced and non-empty, the Cartesian path's SVG
// holds the obstacle and one polyline per arm snapshot, gnuplot runs every
// script cleanly, and without gnuplot the data and scripts are still written.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>

#include "bench_util.hpp"
#include "test_util.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "app/plot.hpp"
#include "bench/writers.hpp"
#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

using namespace armplan;
namespace fs = std::filesystem;
using armplan::testing_util::slurp;

namespace {
// ga>ipopt's best on paper-obstacle, rounded to 4 decimals (the rounding
// pushes joint 1 slightly over its limit: a drawing input, not a verified point).
const std::vector<double> kX = {0.2765, 1.7234, 0.3848, -2.4133, -0.5448,
                                0.5390, 0.5849, 3.5543, 1.9621};

fs::path fresh(const std::string& name) { return armplan::testing_util::fresh_path("plot", name); }

// Distinct plotted series in a gnuplot SVG (each has a group id gnuplot_plot_N).
int series(const std::string& svg) {
  std::set<std::string> ids;
  const std::regex re("<g id=\"gnuplot_plot_([0-9]+)[a-z]?\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    ids.insert((*it)[1]);
  return static_cast<int>(ids.size());
}

int count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}
}  // namespace

TEST(Plot, SolutionFigures) {
  ASSERT_TRUE(have_gnuplot()) << "the test suite needs gnuplot (gnuplot-nox)";
  const TrajectoryProblem p(*builtin_scenario("paper-obstacle"));
  const fs::path dir = fresh("solution");
  PlotOptions o;
  o.snapshots = 7;
  const PlotReport rep = plot_solution(p, kX, "test", dir.string(), o);
  EXPECT_TRUE(rep.gnuplot);
  for (const char* f : {"path.svg", "path.png", "angles.svg", "angles.png", "velocities.svg",
                        "velocities.png", "torques.svg", "torques.png", "arm.gif", "path.gp",
                        "angles.gp", "velocities.gp", "torques.gp", "animation.gp", "motion.dat",
                        "path.dat", "arm.dat", "anim.dat", "via.dat", "obstacles.dat"}) {
    ASSERT_TRUE(fs::exists(dir / f)) << f;
    EXPECT_GT(fs::file_size(dir / f), 0u) << f;
  }
  // PNG and GIF signatures.
  EXPECT_EQ(slurp(dir / "path.png").substr(1, 3), "PNG");
  EXPECT_EQ(slurp(dir / "arm.gif").substr(0, 3), "GIF");
  const std::string svg = slurp(dir / "path.svg");
  EXPECT_NE(svg.find(">obstacle<"), std::string::npos);      // key entry of the obstacle
  EXPECT_NE(svg.find(">arm snapshots<"), std::string::npos);
  // gnuplot gives every plotted series its own group: obstacle + 7 snapshots
  // + path + via point.
  EXPECT_EQ(series(svg), 1 + 7 + 1 + 1) << "series in path.svg";
  // Data: 7 snapshots of base + 3 joints; the via point at t1 on the path.
  EXPECT_EQ(count(slurp(dir / "arm.dat"), "# snapshot"), 7);
  std::istringstream via(slurp(dir / "via.dat"));
  std::string header;
  std::getline(via, header);
  double t, x, y;
  via >> t >> x >> y;
  EXPECT_NEAR(t, kX[7], 1e-9);
  // Torque figure draws the limits of the three joints.
  const std::string tg = slurp(dir / "torques.gp");
  for (const char* lim : {" 45 with lines", " -45 with lines", " 20 with lines", " 5 with lines"})
    EXPECT_NE(tg.find(lim), std::string::npos) << lim;
  // Every script runs again by hand without an error or a warning (gnuplot
  // only reports the number of GIF frames).
  for (const std::string& s : rep.scripts) {
    const std::string cmd = "cd '" + dir.string() + "' && gnuplot '" + s + "' 2> stderr.txt";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << s;
    const std::string err = slurp(dir / "stderr.txt");
    EXPECT_TRUE(err.empty() || err == "60 frames in animation sequence\n") << s << ": " << err;
  }
}

TEST(Plot, FreeWorkspaceHasNoObstacleSeries) {
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  const std::vector<double> x = {1.82, 1.33, -0.41, -2.93, 0.26, 0.21, 0.14, 4.44, 1.14};
  const fs::path dir = fresh("free");
  plot_solution(p, x, "free", dir.string());
  const std::string svg = slurp(dir / "path.svg");
  EXPECT_EQ(svg.find(">obstacle<"), std::string::npos);
  EXPECT_EQ(series(svg), 11 + 1 + 1);
}

TEST(Plot, BenchFigures) {
  const fs::path bdir = fresh("bench");
  bench::Config c = armplan::testing_util::bench_config(bdir, {"paper-free", "paper-obstacle"}, {"ga", "random"}, 2, 1000);
  armplan::testing_util::run_quietly(c);
  const fs::path dir = bdir / "figures";
  const PlotReport rep = plot_bench(bdir.string(), dir.string());
  // 3 per scenario and the aggregated ECDF over both on 3 axes (one
  // dimension: no scaling figure), each as SVG and PNG.
  ASSERT_EQ(rep.figures.size(), 2u * (2 * 3 + 3));
  for (const std::string& f : rep.figures) {
    ASSERT_TRUE(fs::exists(dir / f)) << f;
    EXPECT_GT(fs::file_size(dir / f), 0u) << f;
  }
  const std::string svg = slurp(dir / ("convergence_" + bench::file_tag("paper-free") + ".svg"));
  EXPECT_NE(svg.find(">ga<"), std::string::npos);
  EXPECT_NE(svg.find(">random<"), std::string::npos);
  // The aggregated ECDF's end, against a count from runs.jsonl: (run, target)
  // pairs with the run verified and its best-so-far at or below the target,
  // 16 targets f_ref (1 + 10^(k/5)) per scenario, f_ref its best verified run.
  {
    const auto runs = bench::read_runs((bdir / "runs.jsonl").string());
    std::map<std::string, double> fref;
    for (const auto& r : runs)
      if (r.feasible) fref[r.scenario] = std::min(fref.count(r.scenario) ? fref[r.scenario] : INFINITY, r.fitness);
    for (int which = 0; which < 2; ++which) {
      const std::string solver = which ? "random" : "ga";
      int hit = 0, pairs = 0;
      for (const auto& r : runs) {
        if (r.solver != solver) continue;
        for (int k = -15; k <= 0; ++k, ++pairs)
          hit += r.feasible && r.fitness <= fref[r.scenario] * (1 + std::pow(10.0, k / 5.0));
      }
      // The block of this solver in the data file: its last line.
      std::istringstream in(slurp(dir / ("ecdf_agg_" + bench::file_tag("all") + "_evaluations.dat")));
      std::string line, last;
      int block = -1;
      while (std::getline(in, line)) {
        if (line.rfind("# ", 0) == 0) ++block;
        else if (!line.empty() && block == which) last = line;
      }
      ASSERT_FALSE(last.empty()) << solver;
      const double fraction = std::stod(last.substr(last.find(' ') + 1));
      EXPECT_NEAR(fraction, double(hit) / pairs, 1e-9) << solver;
    }
  }
  const std::string crit = slurp(dir / ("criteria_" + bench::file_tag("paper-obstacle") + ".dat"));
  EXPECT_NE(crit.find("\"paper Table 1\" 7.23 5.78 3.42"), std::string::npos) << crit;
  EXPECT_THROW(plot_bench(fresh("empty").string(), dir.string()), InputError);
}

// gnuplot is started without a shell: a folder name with shell syntax in it
// is only a name (the figures land in it; nothing runs).
TEST(Plot, NoShellInTheFolderName) {
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  const fs::path base = fresh("noshell");
  const fs::path dir = base / "x$(touch PWNED)`touch PWNED2`;touch PWNED3;y";
  const PlotReport rep = plot_solution(p, kX, "test", dir.string());
  EXPECT_TRUE(rep.gnuplot);
  EXPECT_TRUE(fs::exists(dir / "path.svg"));
  for (const fs::path& where : {base, dir, fs::current_path()})
    for (const char* f : {"PWNED", "PWNED2", "PWNED3"}) EXPECT_FALSE(fs::exists(where / f)) << where / f;
}

// Text that reaches a gnuplot script is a string literal, never code: a
// solution title and a scenario file name with quotes, backquotes, $(...),
// a newline followed by ! (gnuplot's shell escape) and @ (its macros) draw as
// text, and nothing runs.
TEST(Plot, HostileNamesAreText) {
  const fs::path base = fresh("hostile");
  fs::create_directories(base);
  const std::string evil = "a'b\"c`touch PWNED4`$(touch PWNED5)\n!touch PWNED6\n@x";
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  const PlotReport rep = plot_solution(p, kX, evil, (base / "solution").string());
  EXPECT_TRUE(rep.gnuplot);
  const std::string svg = slurp(base / "solution" / "path.svg");
  EXPECT_NE(svg.find("`touch PWNED4`$(touch PWNED5)"), std::string::npos);
  EXPECT_NE(svg.find("!touch PWNED6"), std::string::npos);

  // A bench whose scenario is a file with such a name.
  const fs::path yaml = base / "x'`touch PWNED7`$(touch PWNED8).yaml";
  fs::copy_file(fs::path(ARMPLAN_SOURCE_DIR) / "scenarios" / "two-link.yaml", yaml);
  bench::Config c = armplan::testing_util::bench_config((base / "bench"), {yaml.string()}, {"random"}, 1, 200);
  armplan::testing_util::run_quietly(c);
  const PlotReport brep = plot_bench(c.out, (base / "figures").string());
  EXPECT_TRUE(brep.gnuplot);
  bool titled = false;
  for (const std::string& f : brep.figures)
    if (f.rfind("ecdf_", 0) == 0 && f.size() > 4 && f.substr(f.size() - 4) == ".svg")
      titled = titled || slurp(base / "figures" / f).find("`touch PWNED7`$(touch PWNED8)") != std::string::npos;
  EXPECT_TRUE(titled);
  for (const fs::path& where : {base, base / "solution", base / "figures", fs::current_path()})
    for (const char* f : {"PWNED4", "PWNED5", "PWNED6", "PWNED7", "PWNED8"})
      EXPECT_FALSE(fs::exists(where / f)) << where / f;
}
