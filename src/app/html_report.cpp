#include "app/html_report.hpp"

#include <sys/utsname.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "app/plot.hpp"
#include "armplan/bench/bench.hpp"
#include "armplan/bench/references.hpp"
#include "armplan/bench/tables.hpp"
#include "bench/folder.hpp"
#include "bench/writers.hpp"
#include "util/outputs.hpp"
#include "optimizers/parallel.hpp"
#include "armplan/core/input_error.hpp"

#ifndef ARMPLAN_VERSION
#define ARMPLAN_VERSION "unknown"
#endif
#ifndef ARMPLAN_GIT
#define ARMPLAN_GIT "unknown"
#endif

namespace armplan {
namespace fs = std::filesystem;
namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// "**x**" of the Markdown headline as <strong>.
std::string strong(const std::string& md) {
  std::string o;
  bool open = false;
  for (size_t i = 0; i < md.size(); ++i) {
    if (md.compare(i, 2, "**") == 0) {
      o += open ? "</strong>" : "<strong>";
      open = !open;
      ++i;
    } else {
      o += esc(std::string(1, md[i]));
    }
  }
  return o;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += to.size())
    s.replace(pos, from.size(), to);
}

// A gnuplot SVG made fit to inline: no XML prolog or doctype, its ids
// prefixed so that figures do not share clip paths or symbols.
std::string inline_svg(const fs::path& file, int k) {
  std::string s = slurp(file);
  const size_t start = s.find("<svg");
  if (start == std::string::npos) return "";
  s = s.substr(start);
  std::ostringstream p;  // (not string +: GCC 12 warns falsely on it, -Wrestrict)
  p << "f" << k << "-";
  const std::string pre = p.str();
  for (const std::string q : {"'", "\""}) {
    replace_all(s, "id=" + q, "id=" + q + pre);
    replace_all(s, "href=" + q + "#", "href=" + q + "#" + pre);
  }
  replace_all(s, std::string("url(#"), std::string("url(#").append(pre));
  return s;
}

std::string table_html(const bench::Table& t, const std::string& cls) {
  std::ostringstream os;
  os << "<table class=\"" << cls << "\">\n<thead><tr>";
  for (const std::string& h : t.header) os << "<th>" << esc(h) << "</th>";
  os << "</tr></thead>\n<tbody>\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    os << "<tr" << (t.marks[r].empty() ? "" : " class=\"" + t.marks[r] + "\"") << ">";
    for (const std::string& c : t.rows[r]) os << "<td>" << esc(c) << "</td>";
    os << "</tr>\n";
  }
  os << "</tbody></table>\n";
  return os.str();
}

std::string machine() {
  std::ostringstream os;
  utsname u{};
  if (uname(&u) == 0) os << u.sysname << " " << u.release << " " << u.machine;
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      os << "; " << line.substr(line.find(':') + 2);
      break;
    }
  os << "; " << hardware_threads() << " hardware threads";
  return os.str();
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::ostringstream os;
  os << std::put_time(&tm, "%Y-%m-%d %H:%M UTC");
  return os.str();
}

// The mark of a report armplan wrote: a later report may replace that file.
const char* kGenerator = "<meta name=\"generator\" content=\"armplan report\">";

const char* kStyle = R"(
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1400px; color: #222; }
h1 { font-size: 1.6em; } h2 { margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.82em; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; white-space: nowrap; }
th { background: #f0f0f0; } td:first-child, th:first-child { text-align: left; }
tr.best td { background: #dff0d8; font-weight: bold; } tr.not_worse td { background: #f3f9ef; }
tr.paper td { font-style: italic; color: #666; }
figure { display: inline-block; vertical-align: top; width: 49%; margin: 0.4em 0; }
figure svg { width: 100%; height: auto; }
figcaption { font-size: 0.85em; color: #555; }
.note { color: #555; font-size: 0.9em; } .headline { font-size: 1.1em; background: #f7f7f7; padding: 0.6em; }
)";

// After load: each figure checked rendered (an SVG with a non-empty box and
// drawn elements; no image that failed to load), the counts on <body> and in
// the footer.
const char* kCheck = R"(<script>
window.addEventListener('load', function () {
  var figs = document.querySelectorAll('figure.fig'), ok = 0, bad = 0;
  figs.forEach(function (f) {
    var svg = f.querySelector('svg'), good = false;
    if (svg) {
      var b = svg.getBBox();
      good = b.width > 0 && b.height > 0 && svg.querySelectorAll('path, polyline, line').length > 0;
    }
    f.querySelectorAll('img').forEach(function (i) { if (!(i.complete && i.naturalWidth > 0)) good = false; });
    f.dataset.rendered = good ? 'yes' : 'no';
    if (good) ok++; else bad++;
  });
  document.querySelectorAll('img').forEach(function (i) { if (!(i.complete && i.naturalWidth > 0)) bad++; });
  document.body.dataset.figures = figs.length;
  document.body.dataset.rendered = ok;
  document.body.dataset.broken = bad;
  document.body.dataset.tables = document.querySelectorAll('table').length;
  var s = document.getElementById('selfcheck');
  if (s) s.textContent = 'Self-check in this browser: ' + ok + ' of ' + figs.length + ' figures rendered, ' + bad + ' broken.';
});
</script>
)";

}  // namespace

HtmlReportResult write_html_report(const std::string& bench_dir, const std::string& out_arg,
                                   const HtmlReportOptions& options) {
  const fs::path in = bench_dir;
  const bench::BenchFolder folder = bench::open_bench(bench_dir);
  const bench::Config& c = folder.config;
  const std::vector<bench::RunRecord>& runs = folder.runs;
  const fs::path out = out_arg.empty() ? in / "report.html" : fs::path(out_arg);
  ProtectedPaths inputs({}, "the bench folder");
  for (const std::string& f : bench::folder_files()) inputs.add(in / f);
  check_output_file(out, "--out", kGenerator, inputs);  // before any work

  std::vector<bench::ScenarioSummary> summaries;
  for (const std::string& s : c.scenarios) summaries.push_back(bench::summarize_scenario(c, s, runs));
  const std::vector<bench::Rank> ranks = bench::ranking(summaries);
  const bench::Headline head = bench::headline(summaries);

  // Figures: drawn by armplan plot's code as SVG into a scratch folder.
  BenchPlotOptions po;
  po.png = false;
  if (static_cast<int>(c.scenarios.size()) > options.max_scenario_figures) {
    for (const std::string& s : c.scenarios)
      if (bench::family_of(s) == "paper") po.only_scenarios.push_back(s);
    po.per_scenario = !po.only_scenarios.empty();
  }
  // A scratch folder of its own (mkdtemp: never an existing one).
  std::string tmpl = (fs::temp_directory_path() / "armplan-report-figures-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("report: cannot create a scratch folder");
  const fs::path scratch = tmpl;
  struct Remove {  // the scratch folder goes whatever happens
    fs::path p;
    ~Remove() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } remove_scratch{scratch};
  std::map<std::string, std::string> svg;  // figure stem -> inlined SVG
  bool drawn = false;
  if (have_gnuplot()) {
    const PlotReport rep = plot_bench(folder, summaries, scratch.string(), po);
    drawn = rep.gnuplot;
    int k = 0;
    for (const std::string& f : rep.figures)
      if (f.size() > 4 && f.substr(f.size() - 4) == ".svg")
        svg[f.substr(0, f.size() - 4)] = inline_svg(scratch / f, k++);
  }

  HtmlReportResult res;
  res.path = out.string();
  std::ostringstream h;
  int fig_id = 0;
  auto figure = [&](const std::string& stem, const std::string& caption) {
    const auto it = svg.find(stem);
    if (it == svg.end() || it->second.empty()) return std::string();
    ++res.figures;
    return "<figure class=\"fig\" id=\"fig" + std::to_string(fig_id++) + "\">" + it->second +
           "<figcaption>" + esc(caption) + "</figcaption></figure>\n";
  };
  auto table = [&](const bench::Table& t, const std::string& cls) {
    ++res.tables;
    return table_html(t, cls);
  };

  long total_runs = static_cast<long>(runs.size());
  double cpu = 0;
  for (const auto& r : runs) cpu += r.cpu_time_s;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << kGenerator << "\n<title>armplan bench report: " << esc(bench_dir) << "</title>\n<style>" << kStyle
    << "</style>\n</head>\n<body>\n<h1>armplan bench report</h1>\n"
    << "<p class=\"note\">" << total_runs << " runs: " << c.solvers.size() << " solvers x "
    << c.scenarios.size() << " scenarios x " << c.seeds << " seeds, budget "
    << (c.budget > 0 ? std::to_string(c.budget) : std::string("(each solver's default)"))
    << " problem calls per run; " << bench::fmt(cpu / 60, 1)
    << " CPU minutes in the solvers. Runs are reproducible from (scenario, solver, seed).</p>\n";
  h << "<h2 id=\"headline\">Headline</h2>\n<p class=\"headline\">" << strong(bench::headline_text(head))
    << "</p>\n";
  h << "<h2 id=\"ranking\">Ranking</h2>\n<p class=\"note\">Mean rank of the median final fitness "
       "over all runs (infeasible runs last; 1 = best) over the scenarios, with a 95% bootstrap "
       "interval over resampled scenarios.</p>\n"
    << table(bench::ranking_table(ranks), "ranking");
  const bench::Table families = bench::family_table(summaries);
  if (!families.rows.empty())
    h << "<p class=\"note\">By family: mean rank within the family's scenarios.</p>\n"
      << table(families, "families");

  h << "<h2 id=\"ecdf\">Runtime ECDFs, aggregated</h2>\n<p class=\"note\">Fraction of (run, "
       "target) pairs reached, 16 targets f_ref (1 + 10^k), k = -3 ... 0 in steps of 0.2, per "
       "instance, pooled over the instances of a family and over all (COCO's aggregated "
       "runtime ECDF), on the three cost axes: evaluations (problem calls of any kind), "
       "fitness-equivalent evaluations (smooth-form calls weighted by their measured cost) and "
       "CPU seconds.</p>\n";
  std::vector<std::string> groups;
  for (const std::string& s : c.scenarios)
    if (std::find(groups.begin(), groups.end(), bench::family_of(s)) == groups.end())
      groups.push_back(bench::family_of(s));
  groups.insert(groups.begin(), "all");
  for (const std::string& g : groups)
    for (bench::Axis a : bench::kAxes)
      h << figure("ecdf_agg_" + bench::file_tag(g) + "_" + bench::to_string(a),
                  "Aggregated runtime ECDF, " + g + ", " + bench::to_string(a) + " axis");
  h << "<h2 id=\"scaling\">Scaling</h2>\n";
  const std::string sc = figure("scaling_fitness_equivalent", "aRT to 1% against the dimension, fitness-equivalent evaluations") +
                         figure("scaling_cpu_seconds", "aRT to 1% against the dimension, CPU seconds");
  h << (sc.empty() ? "<p class=\"note\">One dimension only, or no figures: no scaling figure.</p>\n" : sc);

  h << "<h2 id=\"scenarios\">Per scenario</h2>\n<p class=\"note\">Statistics of the paper "
       "fitness over the runs whose final point passed verification (continuous time); median, "
       "all runs: an infeasible run counts as +inf, with a 95% bootstrap interval (1000 "
       "resamples). vs best: two-sided Wilcoxon rank-sum against the solver of the lowest such "
       "median, Holm-corrected; green: the best and those not significantly worse at 0.05. "
       "succ: runs that reached f_ref (1 + eps). aRT: COCO's average running time with its "
       "bootstrap interval, on the evaluations axis at 10%, 1%, 0.1%, and to 1% on the "
       "fitness-equivalent and CPU-seconds axes.</p>\n";
  for (const bench::ScenarioSummary& s : summaries) {
    const std::string tag = bench::file_tag(s.scenario);
    h << "<h3 id=\"s-" << esc(tag) << "\">" << esc(s.scenario) << "</h3>\n<p class=\"note\">f_ref = "
      << bench::fmt(s.f_ref, 4) << " (" << esc(s.ref_from) << ")</p>\n"
      << table(bench::scenario_table(s), "scenario")
      << figure("convergence_" + tag, "Convergence on " + s.scenario + ": best-so-far, median and quartiles over the seeds")
      << figure("ecdf_" + tag, "Runtime ECDF on " + s.scenario);
  }

  h << "<h2 id=\"references\">References</h2>\n";
  if (!c.references.empty()) {
    bench::Table t;
    t.header = {"instance", "f_ref", "found by", "seed", "budget"};
    for (const auto& [id, r] : bench::load_references(c.references)) {
      t.rows.push_back({id, bench::fmt(r.fitness, 6), r.solver, std::to_string(r.seed), std::to_string(r.budget)});
      t.marks.push_back("");
    }
    h << "<p class=\"note\">Best-known verified values the targets are built on (re-checked "
         "when this report was made).</p>\n" << table(t, "references");
  } else {
    h << "<p class=\"note\">No references file: each scenario's f_ref is its best verified run "
         "in this bench.</p>\n";
  }
  if (!drawn) h << "<p class=\"note\">gnuplot was not found: no figures.</p>\n";
  h << "<h2 id=\"machine\">Machine and version</h2>\n<p class=\"note\">armplan " << ARMPLAN_VERSION
    << " (" << esc(ARMPLAN_GIT) << "); report made " << now_utc() << "; " << esc(machine())
    << ".</p>\n<p id=\"selfcheck\" class=\"note\"></p>\n" << kCheck << "</body>\n</html>\n";
  bench::write_atomic(out, h.str());
  return res;
}

}  // namespace armplan
