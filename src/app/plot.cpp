#include "app/plot.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "armplan/bench/bench.hpp"
#include "bench/folder.hpp"
#include "bench/writers.hpp"
#include "util/outputs.hpp"
#include "armplan/trajectory/scenario.hpp"

extern char** environ;

namespace armplan {
namespace fs = std::filesystem;
namespace {

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
                         "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
const char* color(int k) { return kColors[k % 10]; }

// The text with each byte that is not part of a valid UTF-8 sequence as '?'
// (the SVG files are UTF-8 XML).
std::string valid_utf8(const std::string& s) {
  std::string o;
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    bool ok = len > 0 && i + len <= s.size() && !(len == 2 && c < 0xc2);
    for (size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 0x2;
    if (ok) {
      o.append(s, i, len);
      i += len;
    } else {
      o += '?';
      ++i;
    }
  }
  return o;
}

// A text as a gnuplot string literal: single-quoted, where gnuplot does no
// backquote (command) substitution, no macro expansion and no backslash
// processing; a quote is doubled; control characters (a newline would end
// the command, and a line starting with ! runs a shell) become spaces.
std::string gp_str(const std::string& s) {
  std::string q = "'";
  for (char c : valid_utf8(s)) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '\'') q += "''";
    else if (u < 0x20 || u == 0x7f) q += ' ';
    else q += c;
  }
  return q + "'";
}

// A label in a data file's first column: double-quoted, with no double quote
// or control character inside (data files are read, never executed).
std::string data_label(const std::string& s) {
  std::string q = "\"";
  for (char c : valid_utf8(s)) {
    const unsigned char u = static_cast<unsigned char>(c);
    q += c == '"' ? '\'' : (u < 0x20 || u == 0x7f) ? ' ' : c;
  }
  return q + "\"";
}

// Header of a script that draws one figure as SVG, then PNG.
std::string terminals(const std::string& stem, int w, int h, const std::string& body,
                      bool png = true) {
  std::ostringstream os;
  os << "# Written by armplan plot; run with: gnuplot " << stem << ".gp\n"
     << "reset\nset terminal svg size " << w << "," << h << " dynamic enhanced font 'Sans,12'\n"
     << "set output '" << stem << ".svg'\n" << body;
  if (png)
    os << "set terminal pngcairo size " << w << "," << h << " enhanced font 'Sans,11'\n"
       << "set output '" << stem << ".png'\nreplot\n";
  os << "unset output\n";
  return os.str();
}

// gnuplot's path on PATH, or empty.
std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path dir = dirs.substr(start, end - start);
    const fs::path candidate = (dir.empty() ? fs::path(".") : dir) / "gnuplot";
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
    start = end + 1;
  }
  return "";
}

// Runs the scripts in one gnuplot process (each starts with reset), started
// without a shell: its argument vector is the script names, its working
// folder the figures' folder, its stderr a file read back for the error. It
// dies with this process (PR_SET_PDEATHSIG): a killed plot leaves no
// gnuplot writing into its staging folder after it.
void run_gnuplot(const fs::path& rel, const std::vector<std::string>& scripts) {
  const fs::path dir = fs::absolute(rel);
  const fs::path err = dir / ".gnuplot-stderr.txt";
  const std::string exe = find_gnuplot();
  if (exe.empty()) throw std::runtime_error("gnuplot is not on the PATH");
  std::vector<std::string> args = {"gnuplot"};
  args.insert(args.end(), scripts.begin(), scripts.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("cannot start gnuplot: " + std::string(std::strerror(errno)));
  if (pid == 0) {  // only async-signal-safe calls until exec
    if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || ::getppid() != parent) _exit(127);
    if (::chdir(dir.c_str()) != 0) _exit(127);
    const int out = ::open("/dev/null", O_WRONLY), e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (out < 0 || e < 0 || ::dup2(out, STDOUT_FILENO) < 0 || ::dup2(e, STDERR_FILENO) < 0) _exit(127);
    ::execve(exe.c_str(), argv.data(), environ);
    _exit(127);
  }
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  std::error_code ec;
  fs::remove(err, ec);
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
    throw std::runtime_error("gnuplot failed in " + dir.string() + ": " + ss.str());
}

std::string num(double v) {
  if (!std::isfinite(v)) return "NaN";
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

}  // namespace

bool have_gnuplot() { return !find_gnuplot().empty(); }

std::string gnuplot_string(const std::string& text) { return gp_str(text); }

void render(StagedOutputs& out, const PlotReport& rep) {
  run_gnuplot(out.staging(), rep.scripts);
  for (const std::string& f : rep.figures) out.adopt(f);
}

void draw_gnuplot(const std::string& dir, const std::vector<std::string>& scripts) {
  run_gnuplot(dir, scripts);
}

PlotReport plot_solution(const TrajectoryProblem& problem, const std::vector<double>& x,
                         const std::string& title, const std::string& dir_name,
                         const PlotOptions& opt) {
  const Scenario& s = problem.scenario();
  const int n = problem.layout().joints;
  const Plan plan = problem.plan(x.data());
  if (!plan.reachable) throw InputError("the solution's final posture is out of reach: nothing to plot");
  StagedOutputs out(dir_name, "--out", "armplan plot", ProtectedPaths(opt.inputs, "the solution"));
  const std::vector<Sample> samples = problem.dense_samples(x.data());
  const Trajectory<double>& traj = *plan.trajectory;

  // motion.dat: t, q1..qn, qd1..qn, tau1..taun
  std::ostringstream motion, path;
  motion << "# t";
  for (const char* p : {"q", "qd", "tau"})
    for (int i = 1; i <= n; ++i) motion << " " << p << i;
  motion << "\n";
  path << "# x y (end effector)\n";
  for (const Sample& sm : samples) {
    motion << num(sm.t);
    for (double v : sm.q) motion << " " << num(v);
    for (double v : sm.qd) motion << " " << num(v);
    for (double v : sm.tau) motion << " " << num(v);
    motion << "\n";
    path << num(sm.x) << " " << num(sm.y) << "\n";
  }
  out.write("motion.dat", motion.str());
  out.write("path.dat", path.str());

  // Arm configuration at time t: base, joint 1..n.
  auto arm_at = [&](double t) {
    std::vector<double> q(n);
    traj.evaluate_at(t, q.data(), nullptr, nullptr);
    std::vector<Vec2<double>> p(n);
    forward_kinematics(s.robot, q.data(), p.data());
    std::ostringstream os;
    os << "0 0\n";
    for (const auto& v : p) os << num(v.x) << " " << num(v.y) << "\n";
    return os.str();
  };
  const double total = traj.total_duration();
  std::ostringstream arm, anim;
  const int K = std::max(2, opt.snapshots);
  for (int k = 0; k < K; ++k) arm << "# snapshot " << k << "\n" << arm_at(total * k / (K - 1)) << "\n\n";
  const int F = std::max(2, opt.frames);
  for (int k = 0; k < F; ++k) anim << "# frame " << k << "\n" << arm_at(total * k / (F - 1)) << "\n\n";
  out.write("arm.dat", arm.str());
  out.write("anim.dat", anim.str());

  std::ostringstream obs;
  obs << "# x y radius\n";
  for (const Circle& c : s.obstacles) obs << num(c.x) << " " << num(c.y) << " " << num(c.radius) << "\n";
  out.write("obstacles.dat", obs.str());

  // Via points: time, end-effector position, q, qd, tau.
  std::ostringstream via;
  via << "# t x y q1..qn qd1..qn tau1..taun at each via point\n";
  double t_via = 0;
  std::vector<double> via_times;
  for (int v = 0; v < s.via_points; ++v) {
    t_via += traj.duration(v);
    via_times.push_back(t_via);
    std::vector<double> q(n), qd(n), qdd(n), tau(n);
    traj.evaluate(v + 1, 0.0, q.data(), qd.data(), qdd.data());
    inverse_dynamics(s.robot, q.data(), qd.data(), qdd.data(), tau.data());
    std::vector<Vec2<double>> p(n);
    forward_kinematics(s.robot, q.data(), p.data());
    via << num(t_via) << " " << num(p[n - 1].x) << " " << num(p[n - 1].y);
    for (auto* vec : {&q, &qd, &tau})
      for (double e : *vec) via << " " << num(e);
    via << "\n";
  }
  out.write("via.dat", via.str());

  // Plot ranges: the arm's reach and the obstacles, with a margin.
  double lo_x = -s.robot.reach(), hi_x = s.robot.reach(), lo_y = -s.robot.reach(), hi_y = s.robot.reach();
  const double pad = 0.1 * s.robot.reach();

  PlotReport rep;
  std::ostringstream gp;
  const std::string esc_title = gp_str(title) + " noenhanced";
  // Cartesian path (figs. 4 and 8).
  gp << "set title " << esc_title << "\nset size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n"
     << "set xrange [" << lo_x - pad << ":" << hi_x + pad << "]\nset yrange [" << lo_y - pad << ":"
     << hi_y + pad << "]\nset grid\nset key top left box opaque\n"
     << "K = " << K << "\nplot ";
  if (!s.obstacles.empty())
    gp << "'obstacles.dat' using 1:2:3 with circles fs transparent solid 0.35 lc rgb '#d62728' "
          "title 'obstacle', \\\n     ";
  gp << "for [k=0:K-1] 'arm.dat' index k using 1:2 with linespoints lw 1.5 pt 7 ps 0.6 lc rgb "
        "'#7f7f7f' title (k == 0 ? 'arm snapshots' : ''), \\\n"
     << "     'path.dat' using 1:2 with lines lw 2.5 lc rgb '#1f77b4' title 'end-effector path'";
  if (s.via_points > 0)
    gp << ", \\\n     'via.dat' using 2:3 with points pt 7 ps 1.6 lc rgb 'black' title 'via point'";
  gp << "\n";
  out.write("path.gp", terminals("path", 720, 640, gp.str()));

  auto time_plot = [&](const std::string& stem, const std::string& ylabel, int first_col,
                       int via_col, const std::string& name, bool limits) {
    std::ostringstream g;
    g << "set title " << esc_title << "\nset xrange [0:" << num(total) << "]\nset xlabel 't (s)'\nset ylabel '" << ylabel
      << "'\nset grid\nset key outside right\n";
    for (double tv : via_times)
      g << "set arrow from " << num(tv) << ", graph 0 to " << num(tv)
        << ", graph 1 nohead dt 2 lc rgb 'black'\n";
    g << "plot ";
    for (int i = 0; i < n; ++i) {
      g << (i ? ", \\\n     " : "") << "'motion.dat' using 1:" << first_col + i
        << " with lines lw 2 lc rgb '" << color(i) << "' title '" << name << "_" << i + 1 << "'";
      if (limits) {
        const double L = s.robot.torque_limits[i];
        g << ", \\\n     " << num(L) << " with lines dt 2 lc rgb '" << color(i) << "' title '|tau_"
          << i + 1 << "| limit', \\\n     " << num(-L) << " with lines dt 2 lc rgb '" << color(i)
          << "' notitle";
      }
    }
    if (s.via_points > 0)
      g << ", \\\n     for [i=0:" << n - 1 << "] 'via.dat' using 1:(column(" << via_col
        << " + i)) with points pt 7 ps 1.3 lc rgb 'black' title (i == 0 ? 'via point' : '')";
    g << "\n";
    out.write((stem + ".gp"), terminals(stem, 860, 480, g.str()));
  };
  time_plot("angles", "joint angle (rad)", 2, 4, "q", false);             // figs. 5, 9
  time_plot("velocities", "joint velocity (rad/s)", 2 + n, 4 + n, "qd", false);  // figs. 6, 10
  time_plot("torques", "joint torque (Nm)", 2 + 2 * n, 4 + 2 * n, "tau", true);  // figs. 7, 11

  std::ostringstream a;
  a << "# Written by armplan plot; run with: gnuplot animation.gp\n"
    << "reset\nset terminal gif animate delay 6 size 520,480 font 'Sans,10'\nset output 'arm.gif'\n"
    << "set size ratio -1\nset xrange [" << lo_x - pad << ":" << hi_x + pad << "]\nset yrange ["
    << lo_y - pad << ":" << hi_y + pad << "]\nset grid\nunset key\nset title " << esc_title << "\n"
    << "do for [k=0:" << F - 1 << "] {\n  plot ";
  if (!s.obstacles.empty())
    a << "'obstacles.dat' using 1:2:3 with circles fs solid 0.35 lc rgb '#d62728', ";
  a << "'path.dat' using 1:2 with lines lc rgb '#9ecae1' lw 2, 'anim.dat' index k using 1:2 with "
       "linespoints lw 3 pt 7 ps 1 lc rgb '#1f4e79'\n}\nunset output\n";
  out.write("animation.gp", a.str());

  rep.scripts = {"path.gp", "angles.gp", "velocities.gp", "torques.gp", "animation.gp"};
  if (have_gnuplot()) {
    rep.gnuplot = true;
    rep.figures = {"path.svg", "path.png", "angles.svg", "angles.png", "velocities.svg",
                   "velocities.png", "torques.svg", "torques.png", "arm.gif"};
    render(out, rep);
  }
  out.commit();
  return rep;
}

namespace {

const char* axis_label(bench::Axis a) {
  switch (a) {
    case bench::Axis::evaluations: return "evaluations (calls of any kind)";
    case bench::Axis::fitness_equivalent: return "fitness-equivalent evaluations";
    case bench::Axis::cpu_seconds: return "CPU seconds";
  }
  return "";
}

// Across the scenarios (COCO's aggregated views): the runtime ECDF of
// (run, target) pairs per family and overall on each cost axis, and aRT to
// 1% against the dimension (scaling) on the fitness-equivalent and CPU axes.
void plot_across(const bench::Config& config, const std::vector<bench::RunRecord>& runs,
                 const std::vector<bench::ScenarioSummary>& summaries, StagedOutputs& out,
                 bool png, PlotReport& rep) {
  for (const bench::AggregatedEcdf& e : bench::aggregated_ecdfs(config, runs, summaries)) {
    if (e.fractions.empty()) continue;
    const std::string stem =
        "ecdf_agg_" + bench::file_tag(e.group) + "_" + bench::to_string(e.axis);
    std::ostringstream d, arr;
    arr << "array S[" << e.fractions.size() << "] = [";
    for (size_t k = 0; k < e.fractions.size(); ++k) {
      const auto& [solver, fr] = e.fractions[k];
      arr << (k ? ", " : "") << gp_str(solver);
      d << "# " << solver << ": budget fraction\n";
      for (size_t g = 0; g < e.grid.size(); ++g) d << num(e.grid[g]) << " " << num(fr[g]) << "\n";
      d << "\n\n";
    }
    arr << "]\ndash(k) = 1 + int((k - 1) / 8)\n";
    int instances = 0;
    for (const std::string& s : config.scenarios)
      instances += e.group == "all" || bench::family_of(s) == e.group;
    if (e.group != "all" && instances < 2) continue;  // one instance: its own ECDF figure
    out.write((stem + ".dat"), d.str());
    std::ostringstream g;
    g << arr.str() << "set title "
      << gp_str("runtime ECDF, " + e.group + " (" + std::to_string(instances) +
                " instances): (run, target) pairs, 16 targets f_ref (1 + 10^-3 ... 1) per instance")
      << " noenhanced\n"
      << "set logscale x\nset format x '10^{%T}'\nset xlabel '" << axis_label(e.axis) << "'\n"
      << "set ylabel 'fraction of (run, target) pairs reached'\nset yrange [0:1]\nset grid\n"
      << "set key outside right noenhanced\n"
      << "plot for [k=1:" << e.fractions.size() << "] '" << stem
      << ".dat' index (k-1) using 1:2 with steps lw 2 lc k dt dash(k) title S[k]\n";
    out.write((stem + ".gp"), terminals(stem, 980, 560, g.str(), png));
    rep.add(stem, png);
  }
  const std::vector<bench::ScalingPoint> sc = bench::scaling(config, runs, summaries);
  std::set<int> dims;
  for (const auto& p : sc) dims.insert(p.dimension);
  if (dims.size() < 2) return;  // one dimension: nothing to scale against
  std::vector<std::string> solvers;
  for (const std::string& s : config.solvers)
    for (const auto& p : sc)
      if (p.solver == s) {
        solvers.push_back(s);
        break;
      }
  std::ostringstream d, arr;
  arr << "array S[" << solvers.size() << "] = [";
  for (size_t k = 0; k < solvers.size(); ++k) {
    arr << (k ? ", " : "") << gp_str(solvers[k]);
    d << "# " << solvers[k] << ": dimension aRT_1pct_fitness_equivalent aRT_1pct_cpu_seconds\n";
    for (const auto& p : sc)
      if (p.solver == solvers[k])
        d << p.dimension << " " << num(p.aRT_on(bench::Axis::fitness_equivalent)) << " "
          << num(p.aRT_on(bench::Axis::cpu_seconds)) << "\n";
    d << "\n\n";
  }
  arr << "]\ndash(k) = 1 + int((k - 1) / 8)\n";
  out.write("scaling.dat", d.str());
  for (const auto& [stem, col, label] :
       {std::tuple<std::string, int, std::string>{"scaling_fitness_equivalent", 2,
                                                  "aRT to 1%, fitness-equivalent evaluations"},
        {"scaling_cpu_seconds", 3, "aRT to 1%, CPU seconds"}}) {
    bool any = false;  // a finite aRT to draw
    for (const auto& p : sc)
      any = any || std::isfinite(p.aRT_on(col == 2 ? bench::Axis::fitness_equivalent : bench::Axis::cpu_seconds));
    if (!any) continue;
    std::ostringstream g;
    g << arr.str() << "set title 'scaling: aRT to f_{ref} (1 + 1%) against the number of genes, "
      << "runs of each dimension pooled (missing: no success)'\n"
      << "set logscale y\nset xlabel 'dimension (genes)'\nset ylabel '" << label << "'\n"
      << "set xtics (";
    int k = 0;
    for (int dim : dims) g << (k++ ? ", " : "") << dim;
    g << ")\nset grid\nset key outside right noenhanced\nset offsets 0.5, 0.5, 0, 0\n"
      << "plot for [k=1:" << solvers.size() << "] 'scaling.dat' index (k-1) using 1:" << col
      << " with linespoints lw 2 pt 7 lc k dt dash(k) title S[k]\n";
    out.write((stem + ".gp"), terminals(stem, 980, 560, g.str(), png));
    rep.add(stem, png);
  }
}

}  // namespace

PlotReport plot_bench(const std::string& bench_dir, const std::string& out_dir,
                      const BenchPlotOptions& options) {
  // What the bench logged, read by the bench's own reader and aggregated by
  // its own functions: the figures show the numbers of its tables.
  const bench::BenchFolder b = bench::open_bench(bench_dir);
  std::vector<bench::ScenarioSummary> summaries;
  for (const std::string& scen : b.config.scenarios)
    summaries.push_back(bench::summarize_scenario(b.config, scen, b.runs));
  return plot_bench(b, summaries, out_dir, options);
}

PlotReport plot_bench(const bench::BenchFolder& bench, const std::vector<bench::ScenarioSummary>& summaries,
                      const std::string& out_dir, const BenchPlotOptions& options) {
  const bench::Config& config = bench.config;
  const std::vector<bench::RunRecord>& runs = bench.runs;
  ProtectedPaths inputs(options.inputs, "the bench folder");
  for (const std::string& f : bench::folder_files()) inputs.add(fs::path(config.out) / f);
  StagedOutputs out(out_dir, "--out", "armplan plot", inputs);

  PlotReport rep;
  for (size_t si = 0; si < config.scenarios.size(); ++si) {
    const std::string& scen = config.scenarios[si];
    const std::vector<bench::RunRecord> sr = bench::of(runs, scen);
    if (sr.empty() || !options.per_scenario) continue;
    if (!options.only_scenarios.empty() &&
        std::find(options.only_scenarios.begin(), options.only_scenarios.end(), scen) ==
            options.only_scenarios.end())
      continue;
    const bench::ScenarioSummary& summary = summaries[si];
    const bench::Curves curves = bench::curves(sr, config.solvers, summary.f_ref);
    std::vector<std::string> names;
    for (const auto& series : curves.series) names.push_back(series.solver);
    const std::string tag = bench::file_tag(scen);
    std::ostringstream cd, ed, bd, arr;
    arr << "array S[" << names.size() << "] = [";
    double lowest = INFINITY;
    for (size_t k = 0; k < curves.series.size(); ++k) {
      const auto& series = curves.series[k];
      arr << (k ? ", " : "") << gp_str(series.solver);
      cd << "# " << series.solver << ": evaluations q25 median q75\n";
      ed << "# " << series.solver << ": evaluations fraction\n";
      for (size_t g = 0; g < curves.grid.size(); ++g) {
        cd << curves.grid[g] << " " << num(series.q25[g]) << " " << num(series.median[g]) << " "
           << num(series.q75[g]) << "\n";
        ed << curves.grid[g] << " " << series.ecdf[g] << "\n";
        if (std::isfinite(series.median[g]) && series.median[g] > 0)
          lowest = std::min(lowest, series.median[g]);
      }
      cd << "\n\n";
      ed << "\n\n";
    }
    arr << "]\ndash(k) = 1 + int((k - 1) / 8)\n";
    // Without a finite best-so-far (no run ever feasible) there is no curve.
    const bool has_convergence = std::isfinite(lowest);
    if (!has_convergence) lowest = 1;
    bool has_criteria = paper_table1(scen).has_value();
    bd << "# solver t_T f_q f_c (medians over the feasible runs)\n";
    if (const auto paper = paper_table1(scen))
      bd << data_label("paper Table 1") << " " << paper->t_T << " " << paper->f_q << " " << paper->f_c
         << "\n";
    for (const bench::CriteriaMedians& m : bench::criteria_medians(sr, config.solvers)) {
      has_criteria = true;
      bd << data_label(m.solver) << " " << num(m.t_T) << " " << num(m.f_q) << " " << num(m.f_c) << "\n";
    }
    out.write(("convergence_" + tag + ".dat"), cd.str());
    out.write(("ecdf_" + tag + ".dat"), ed.str());
    out.write(("criteria_" + tag + ".dat"), bd.str());
    const std::string N = std::to_string(names.size());
    std::ostringstream g1;
    g1 << arr.str() << "set title "
       << gp_str("convergence on " + scen + ": best-so-far paper fitness, median and quartiles over seeds")
       << " noenhanced\n"
       << "set logscale x\nset xlabel 'evaluations'\nset ylabel 'paper fitness'\nset grid\n"
       << "set key outside right noenhanced\nset yrange [" << num(0.97 * lowest) << ":" << num(2.5 * lowest) << "]\n"
       << "plot for [k=1:" << N << "] 'convergence_" << tag << ".dat' index (k-1) using 1:2:4 with "
          "filledcurves fs transparent solid 0.10 noborder lc k notitle, \\\n"
       << "     for [k=1:" << N << "] 'convergence_" << tag
       << ".dat' index (k-1) using 1:3 with lines lw 2 lc k dt dash(k) title S[k]\n";
    out.write(("convergence_" + tag + ".gp"), terminals("convergence_" + tag, 980, 560, g1.str(), options.png));
    std::ostringstream g2;
    g2 << arr.str() << "set title "
       << gp_str("runtime ECDF on " + scen + ": 16 targets f_ref (1 + 10^-3 ... 1)") << " noenhanced\n"
       << "set logscale x\nset xlabel 'evaluations'\nset ylabel 'fraction of (run, target) pairs reached'\n"
       << "set yrange [0:1]\nset grid\nset key outside right noenhanced\n"
       << "plot for [k=1:" << N << "] 'ecdf_" << tag << ".dat' index (k-1) using 1:2 with steps lw 2 lc k dt dash(k) title S[k]\n";
    out.write(("ecdf_" + tag + ".gp"), terminals("ecdf_" + tag, 980, 560, g2.str(), options.png));
    std::ostringstream g3;
    g3 << "set title "
       << gp_str("criteria on " + scen + " (medians over feasible runs), cf. the paper's fig. 12")
       << " noenhanced\n"
       << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.85 border -1\n"
       << "set boxwidth 0.9\nset xtics rotate by -40 left noenhanced\nset grid ytics\nset key top right\n"
       << "set ylabel 'value'\nset yrange [0:*]\nset bmargin 10\nset rmargin 8\n"
       << "plot 'criteria_" << tag << ".dat' using 2:xtic(1) title 't_T (s)', '' using 3 title 'f_q (rad)', "
          "'' using 4 title 'f_c (m)'\n";
    out.write(("criteria_" + tag + ".gp"), terminals("criteria_" + tag, 980, 620, g3.str(), options.png));
    if (has_convergence) rep.add("convergence_" + tag, options.png);
    rep.add("ecdf_" + tag, options.png);
    if (has_criteria) rep.add("criteria_" + tag, options.png);
  }
  plot_across(config, runs, summaries, out, options.png, rep);
  if (have_gnuplot()) {
    rep.gnuplot = true;
    if (!rep.scripts.empty()) render(out, rep);
  } else {
    rep.figures.clear();
  }
  out.commit();
  return rep;
}

}  // namespace armplan
