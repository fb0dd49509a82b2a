#include "armplan/bench/tables.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "bench/writers.hpp"
#include "armplan/trajectory/scenario.hpp"

namespace armplan::bench {
namespace {

std::string fmt_count(double v) { return std::isinf(v) ? "inf" : fmt(v, 0); }

// "best", "~ (p 0.31)": not significantly worse than the best, "p 0.002":
// worse at 0.05 (Holm-adjusted two-sided rank-sum), "-": no runs.
std::string vs_best(const SolverSummary& v) {
  if (v.is_best) return "best";
  if (std::isnan(v.p_vs_best)) return "-";
  std::ostringstream p;
  if (v.p_vs_best < 1e-4)
    p << "< 0.0001";
  else
    p << std::setprecision(2) << v.p_vs_best;
  return v.not_worse ? "~ (p " + p.str() + ")" : "p " + p.str();
}

std::vector<size_t> shown_targets() {
  std::vector<size_t> out;
  for (double e : kShownEps)
    for (size_t k = 0; k < kTargetEps.size(); ++k)
      if (kTargetEps[k] == e) out.push_back(k);
  return out;
}

size_t one_percent() {
  for (size_t k = 0; k < kTargetEps.size(); ++k)
    if (kTargetEps[k] == 0.01) return k;
  return kTargetEps.size();
}

// "value [lo, hi]" of an aRT; "inf" without a success; "-" without data.
std::string art_cell(const SolverSummary& v, Axis axis, size_t k) {
  const auto& a = v.aRT_on(axis);
  const auto& ci = v.aRT_ci_on(axis);
  if (k >= a.size()) return "-";
  auto f = [&](double x) {
    return axis == Axis::cpu_seconds ? (std::isinf(x) ? std::string("inf") : fmt(x, 3)) : fmt_count(x);
  };
  std::string out = f(a[k]);
  if (k < ci.size() && std::isfinite(a[k])) out += " [" + f(ci[k].lower) + ", " + f(ci[k].upper) + "]";
  return out;
}

std::string percent(double e) {
  std::ostringstream os;
  os << e * 100 << "%";
  return os.str();
}

}  // namespace

Table scenario_table(const ScenarioSummary& s) {
  Table t;
  t.header = {"solver", "feasible", "best", "median", "mean", "worst", "std",
              "median, all runs [95% CI]", "vs best"};
  for (double e : kShownEps) t.header.push_back("succ " + percent(e));
  for (double e : kShownEps) t.header.push_back("aRT " + percent(e) + ", evals [95% CI]");
  t.header.push_back("aRT 1%, fitness-eq. [95% CI]");
  t.header.push_back("aRT 1%, CPU s [95% CI]");
  t.header.push_back("median time (s)");
  if (const auto paper = paper_table1(s.scenario)) {
    const std::string f = fmt(paper->fitness, 2);
    std::vector<std::string> row = {"paper, Table 1 (one GA run, f implied by its criteria)",
                                    "1 run", f, f, f, f, "-", "", ""};
    row.resize(t.header.size());
    t.rows.push_back(row);
    t.marks.push_back("paper");
  }
  for (const SolverSummary& v : s.solvers) {
    std::vector<std::string> row = {
        v.solver, std::to_string(v.feasible) + "/" + std::to_string(v.runs), fmt(v.best, 4),
        fmt(v.median, 4), fmt(v.mean, 4), fmt(v.worst, 4), fmt(v.stddev, 4),
        fmt(v.median_all, 4) + " [" + fmt(v.median_ci.lower, 4) + ", " + fmt(v.median_ci.upper, 4) + "]",
        vs_best(v)};
    const std::vector<size_t> shown = shown_targets();
    for (size_t k : shown)
      row.push_back(k < v.successes.size() ? std::to_string(v.successes[k]) + "/" + std::to_string(v.runs) : "-");
    for (size_t k : shown) row.push_back(art_cell(v, Axis::evaluations, k));
    row.push_back(art_cell(v, Axis::fitness_equivalent, one_percent()));
    row.push_back(art_cell(v, Axis::cpu_seconds, one_percent()));
    row.push_back(fmt(v.median_time_s, 3));
    t.rows.push_back(std::move(row));
    t.marks.push_back(v.is_best ? "best" : v.not_worse ? "not_worse" : std::isnan(v.p_vs_best) ? "" : "worse");
  }
  return t;
}

Table ranking_table(const std::vector<Rank>& ranks) {
  Table t;
  t.header = {"solver", "mean rank [95% CI]", "scenarios"};
  for (size_t k = 0; k < ranks.size(); ++k) {
    const Rank& r = ranks[k];
    t.rows.push_back({r.solver,
                      fmt(r.mean_rank, 2) + " [" + fmt(r.ci.lower, 2) + ", " + fmt(r.ci.upper, 2) + "]",
                      std::to_string(r.scenarios)});
    t.marks.push_back(k == 0 ? "best" : "");
  }
  return t;
}

Table family_table(const std::vector<ScenarioSummary>& summaries) {
  Table t;
  t.header = {"family", "scenarios", "1st: mean rank [95% CI]", "2nd", "3rd"};
  std::vector<std::string> families;
  for (const ScenarioSummary& s : summaries)
    if (std::find(families.begin(), families.end(), family_of(s.scenario)) == families.end())
      families.push_back(family_of(s.scenario));
  for (const std::string& f : families) {
    std::vector<ScenarioSummary> in;
    for (const ScenarioSummary& s : summaries)
      if (family_of(s.scenario) == f) in.push_back(s);
    if (in.size() < 2) continue;
    const std::vector<Rank> r = ranking(in);
    std::vector<std::string> row = {f, std::to_string(in.size())};
    for (size_t k = 0; k < 3; ++k)
      row.push_back(k < r.size() ? r[k].solver + ": " + fmt(r[k].mean_rank, 2) + " [" +
                                       fmt(r[k].ci.lower, 2) + ", " + fmt(r[k].ci.upper, 2) + "]"
                                 : "-");
    t.rows.push_back(std::move(row));
    t.marks.push_back("");
  }
  return t;
}

std::string headline_text(const Headline& h) {
  if (h.winner.empty()) return "Fewer than two solvers ran: no ranking.";
  std::ostringstream os;
  if (h.tie) {
    os << "**" << h.winner << "** and **" << h.runner_up << "** tie over the " << h.scenarios
       << " scenarios: " << h.runner_up << "'s mean rank differs from " << h.winner << "'s by "
       << fmt(h.rank_gap, 2) << " places [95% CI " << fmt(h.rank_gap_ci.lower, 2) << ", "
       << fmt(h.rank_gap_ci.upper, 2) << "], an interval that does not lie above 0; "
       << h.runner_up << "'s median final fitness is " << fmt(h.fitness_ratio, 4) << " times "
       << h.winner << "'s on the median scenario [95% CI " << fmt(h.fitness_ratio_ci.lower, 4)
       << ", " << fmt(h.fitness_ratio_ci.upper, 4) << "]. " << h.winner << " is the best solver on "
       << h.best << " of " << h.scenarios << " scenarios and not significantly worse than the best on "
       << h.not_worse << ".";
    return os.str();
  }
  os << "**" << h.winner << "** has the best mean rank over the " << h.scenarios
     << " scenarios; the runner-up, " << h.runner_up << ", ranks " << fmt(h.rank_gap, 2)
     << " places lower on average [95% CI " << fmt(h.rank_gap_ci.lower, 2) << ", "
     << fmt(h.rank_gap_ci.upper, 2) << "], and its median final fitness is "
     << fmt(h.fitness_ratio, 4) << " times " << h.winner << "'s on the median scenario [95% CI "
     << fmt(h.fitness_ratio_ci.lower, 4) << ", " << fmt(h.fitness_ratio_ci.upper, 4) << "]. "
     << h.winner << " is the best solver on " << h.best << " of " << h.scenarios
     << " scenarios and not significantly worse than the best on " << h.not_worse << ".";
  return os.str();
}

std::string markdown(const Table& t) {
  std::ostringstream md;
  md << "|";
  for (const std::string& h : t.header) md << " " << h << " |";
  md << "\n|";
  for (size_t k = 0; k < t.header.size(); ++k) md << "---|";
  md << "\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    md << "|";
    for (size_t k = 0; k < t.rows[r].size(); ++k) {
      std::string cell = t.rows[r][k];
      if (k == 0 && t.marks[r] == "best") cell = "**" + cell + "**";
      if (k == 0 && t.marks[r] == "paper") cell = "*" + cell + "*";
      if (cell == "best") cell = "**best**";
      md << " " << cell << " |";
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace armplan::bench
