// The bench's outputs: summary.md, summary.csv, summary.json, runs.csv,
// ecdf.csv, convergence.csv, each from the aggregates.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "armplan/bench/bench.hpp"
#include "bench/json.hpp"
#include "armplan/bench/tables.hpp"
#include "bench/writers.hpp"
#include "util/files.hpp"
#include "util/hash.hpp"
#include "armplan/trajectory/scenario.hpp"

namespace armplan::bench {
namespace fs = std::filesystem;

std::string fmt(double v, int precision) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << v;
  return os.str();
}

std::string file_tag(const std::string& text) {
  std::string t;
  for (char c : text.substr(0, 60)) t += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
  char hash[9];
  std::snprintf(hash, sizeof hash, "%08x", static_cast<unsigned>(fnv1a(text) >> 32));
  t += '-';
  t.append(hash);
  return t;
}

std::string csv_text(const std::string& text) {
  std::string q = "\"";
  for (char c : text) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void write_atomic(const fs::path& path, const std::string& text) {
  // A hidden temporary of this process beside the file; one a killed
  // writer left is removed first.
  std::string stem(".");
  stem.append(path.filename().string()).append(".tmp-");
  remove_leftovers_of_dead_writers(path.parent_path(), stem);
  std::error_code ec;
  const fs::path tmp = path.parent_path() / std::string(stem).append(std::to_string(::getpid()));
  try {
    write_file_synced(tmp, text);  // a full disk shows here
  } catch (const std::system_error& e) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path.string() + " (" + e.code().message() + ")");
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path.string() + " (renaming its temporary: " +
                             ec.message() + ")");
  }
  sync_folder(path.parent_path());
}

namespace {

std::string md_header(const Config& c) {
  std::ostringstream md;
  md << "# armplan bench\n\n"
     << c.seeds << " seeds per solver, budget "
     << (c.budget > 0 ? std::to_string(c.budget) : std::string("(each solver's default)"))
     << " evaluations per run. Statistics of the paper fitness over the runs whose final point "
        "passed verification (continuous time). Targets f_ref (1 + eps), eps = 10%, 1%, 0.1% here "
        "(summary.json and summary.csv: 100%, 30%, 10%, 3%, 1%, 0.3%, 0.1%); "
        "succ = runs that reached the target (feasible final point); aRT = COCO's average "
        "running time: the cost of all runs (to the target for the successful ones) over the "
        "successes, on three cost axes: evals (one call of the problem, paper fitness or smooth "
        "form, is one evaluation), fitness-eq. (smooth-form calls weighted by their cost "
        "relative to a fitness call on the instance, cost_weights.json) and CPU s (the run's "
        "CPU seconds when the call that reached the target returned). Intervals: 95% bootstrap "
        "(1000 resamples of the runs). Median, all runs: an infeasible run counts as +inf. "
        "vs best: two-sided Wilcoxon rank-sum of the final fitness (infeasible runs last) "
        "against the solver with the lowest such median, Holm-corrected over the solvers; ~ "
        "marks not significantly worse at 0.05.\n";
  return md.str();
}

std::string md_scenario(const ScenarioSummary& s) {
  return "\n## " + s.scenario + "\n\nf_ref = " + fmt(s.f_ref, 4) + " (" + s.ref_from + ")\n\n" +
         markdown(scenario_table(s));
}

std::string csv_scenario(const ScenarioSummary& s) {
  std::ostringstream csv;
  for (const SolverSummary& v : s.solvers) {
    csv << csv_text(s.scenario) << "," << csv_text(v.solver) << "," << v.runs << "," << v.feasible << ","
        << fmt(v.best, 8) << "," << fmt(v.median, 8) << "," << fmt(v.mean, 8) << ","
        << fmt(v.worst, 8) << "," << fmt(v.stddev, 8) << "," << fmt(s.f_ref, 8);
    for (size_t k = 0; k < v.successes.size(); ++k) {
      csv << "," << v.successes[k];
      for (Axis a : kAxes) csv << "," << fmt(v.aRT_on(a)[k], a == Axis::cpu_seconds ? 4 : 1);
    }
    csv << "," << fmt(v.median_time_s, 4) << "," << fmt(v.median_all, 8) << ","
        << fmt(v.median_ci.lower, 8) << "," << fmt(v.median_ci.upper, 8) << ","
        << fmt(v.p_vs_best, 6) << "," << v.not_worse << "\n";
  }
  return csv.str();
}

nlohmann::ordered_json number_list(const std::vector<double>& v) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (double x : v) j.push_back(number_or_null(x));
  return j;
}

nlohmann::ordered_json interval_list(const std::vector<Interval95>& v) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const Interval95& i : v) j.push_back({number_or_null(i.lower), number_or_null(i.upper)});
  return j;
}

nlohmann::ordered_json json_scenario(const ScenarioSummary& s) {
  nlohmann::ordered_json j;
  j["scenario"] = s.scenario;
  j["f_ref"] = number_or_null(s.f_ref);
  j["f_ref_from"] = s.ref_from;
  j["solvers"] = nlohmann::ordered_json::array();
  for (const SolverSummary& v : s.solvers) {
    j["solvers"].push_back({{"solver", v.solver}, {"runs", v.runs}, {"feasible", v.feasible},
                            {"best", number_or_null(v.best)}, {"median", number_or_null(v.median)},
                            {"mean", number_or_null(v.mean)}, {"worst", number_or_null(v.worst)},
                            {"std", number_or_null(v.stddev)}, {"successes", v.successes},
                            {"median_time_s", v.median_time_s},
                            {"aRT", number_list(v.aRT_on(Axis::evaluations))},
                            {"aRT_ci", interval_list(v.aRT_ci_on(Axis::evaluations))},
                            {"aRT_fitness_equivalent", number_list(v.aRT_on(Axis::fitness_equivalent))},
                            {"aRT_fitness_equivalent_ci", interval_list(v.aRT_ci_on(Axis::fitness_equivalent))},
                            {"aRT_cpu_seconds", number_list(v.aRT_on(Axis::cpu_seconds))},
                            {"aRT_cpu_seconds_ci", interval_list(v.aRT_ci_on(Axis::cpu_seconds))},
                            {"median_all", number_or_null(v.median_all)},
                            {"median_all_ci", interval_list({v.median_ci})[0]},
                            {"is_best", v.is_best}, {"not_worse", v.not_worse},
                            {"p_vs_best", number_or_null(v.p_vs_best)}});
  }
  j["pairwise"] = nlohmann::ordered_json::array();  // rank-sum, Holm over all pairs
  for (const PairTest& t : s.pairs)
    j["pairwise"].push_back({{"a", t.a}, {"b", t.b}, {"u", t.u}, {"p", number_or_null(t.p)},
                             {"p_holm", number_or_null(t.p_holm)}});
  return j;
}

void curves_csv(const std::string& scenario, const Curves& c, std::ostream& ecdf,
                std::ostream& conv) {
  for (const Curves::Series& s : c.series)
    for (size_t k = 0; k < c.grid.size(); ++k) {
      ecdf << csv_text(scenario) << "," << csv_text(s.solver) << "," << c.grid[k] << "," << fmt(s.ecdf[k], 6) << "\n";
      conv << csv_text(scenario) << "," << csv_text(s.solver) << "," << c.grid[k] << "," << fmt(s.q25[k], 6) << ","
           << fmt(s.median[k], 6) << "," << fmt(s.q75[k], 6) << "\n";
    }
}

std::string runs_csv(const std::vector<RunRecord>& runs) {
  std::ostringstream rc;
  rc << "scenario,solver,seed,budget,fitness,f_ot,f_q,f_c,t_T,collision,feasible,"
        "peak_torque_ratio,min_clearance,eval_fitness,eval_objective,eval_gradient,"
        "eval_constraints,eval_jacobian,evaluations,wall_time_s,cpu_time_s,status,verdict\n";
  for (const RunRecord& r : runs)
    rc << csv_text(r.scenario) << "," << csv_text(r.solver) << "," << r.seed << "," << r.budget << ","
       << fmt(r.fitness, 8) << "," << fmt(r.f_ot, 8) << "," << fmt(r.f_q, 8) << ","
       << fmt(r.f_c, 8) << "," << fmt(r.t_T, 8) << "," << r.collision << "," << r.feasible << ","
       << fmt(r.peak_torque_ratio, 8) << "," << fmt(r.min_clearance, 8) << "," << r.counts.fitness
       << "," << r.counts.objective << "," << r.counts.gradient << "," << r.counts.constraints
       << "," << r.counts.jacobian << "," << r.evaluations << "," << fmt(r.wall_time_s, 4) << ","
       << fmt(r.cpu_time_s, 4) << "," << csv_text(r.status) << "," << verdict(r) << "\n";
  return rc.str();
}

}  // namespace

void write_outputs(const Config& c, const std::vector<RunRecord>& all) {
  const fs::path dir = c.out;
  const std::vector<RunRecord> runs = select(c, all);
  std::ostringstream md, csv, ecdf, conv;
  nlohmann::ordered_json js;
  js["budget"] = c.budget;
  js["seeds"] = c.seeds;
  js["targets_eps"] = kTargetEps;
  nlohmann::ordered_json weights = nlohmann::ordered_json::object();
  for (const auto& [scenario, w] : c.weights)
    weights[scenario] = {{"smooth_value", w.smooth_value}, {"smooth_derivatives", w.smooth_derivatives}};
  js["cost_weights"] = weights;
  js["evaluations"] = "problem calls of any kind: paper fitness (plain or penalized) and smooth "
                      "form (with or without derivatives), from the problem's evaluation log";
  js["scenarios"] = nlohmann::ordered_json::array();
  md << md_header(c);
  csv << "scenario,solver,runs,feasible,best,median,mean,worst,std,f_ref";
  for (double e : kTargetEps)
    csv << ",succ_" << e << ",aRT_" << e << ",aRT_fe_" << e << ",aRT_cpu_s_" << e;
  csv << ",median_time_s,median_all,median_all_lo,median_all_hi,p_vs_best,not_worse\n";
  ecdf << "scenario,solver,evaluations,fraction\n";
  conv << "scenario,solver,evaluations,q25,median,q75\n";
  std::vector<ScenarioSummary> summaries;
  for (const std::string& scenario : c.scenarios) {
    const ScenarioSummary s = summarize_scenario(c, scenario, runs);
    md << md_scenario(s);
    csv << csv_scenario(s);
    js["scenarios"].push_back(json_scenario(s));
    curves_csv(scenario, curves(of(runs, scenario), c.solvers, s.f_ref), ecdf, conv);
    summaries.push_back(s);
  }
  // Across the scenarios: ranking, aggregated ECDFs, scaling.
  const std::vector<Rank> ranks = ranking(summaries);
  const Headline head = headline(summaries);
  md << "\n## Across the " << summaries.size() << " scenarios\n\n" << headline_text(head) << "\n\n"
     << "Mean rank of the median final fitness over all runs (infeasible last; 1 = best), with a "
        "95% bootstrap interval over resampled scenarios. Aggregated runtime ECDFs per family "
        "and overall, on the three cost axes: ecdf_aggregated.csv; aRT to 1% against the "
        "dimension: scaling.csv.\n\n"
     << markdown(ranking_table(ranks));
  const Table families = family_table(summaries);
  if (!families.rows.empty())
    md << "\nBy family (mean rank within the family's scenarios):\n\n" << markdown(families);
  nlohmann::ordered_json jr = nlohmann::ordered_json::array();
  for (const Rank& r : ranks)
    jr.push_back({{"solver", r.solver}, {"mean_rank", number_or_null(r.mean_rank)},
                  {"ci", {number_or_null(r.ci.lower), number_or_null(r.ci.upper)}},
                  {"scenarios", r.scenarios}});
  js["headline"] = {{"winner", head.tie ? "" : head.winner},
                    {"first", head.winner}, {"runner_up", head.runner_up}, {"tie", head.tie},
                    {"rank_gap", number_or_null(head.rank_gap)},
                    {"rank_gap_ci", {number_or_null(head.rank_gap_ci.lower), number_or_null(head.rank_gap_ci.upper)}},
                    {"fitness_ratio", number_or_null(head.fitness_ratio)},
                    {"fitness_ratio_ci", {number_or_null(head.fitness_ratio_ci.lower), number_or_null(head.fitness_ratio_ci.upper)}},
                    {"scenarios", head.scenarios}, {"best", head.best}, {"not_worse", head.not_worse}};
  js["ranking"] = jr;
  std::ostringstream agg, sc;
  agg << "group,axis,solver,budget,fraction\n";
  for (const AggregatedEcdf& e : aggregated_ecdfs(c, runs, summaries))
    for (const auto& [solver, fr] : e.fractions)
      for (size_t k = 0; k < e.grid.size(); ++k)
        agg << csv_text(e.group) << "," << to_string(e.axis) << "," << csv_text(solver) << ","
            << (e.axis == Axis::cpu_seconds ? fmt(e.grid[k], 6) : fmt(e.grid[k], 1)) << ","
            << fmt(fr[k], 6) << "\n";
  sc << "dimension,solver,runs,successes,aRT_1pct,aRT_1pct_fe,aRT_1pct_cpu_s\n";
  nlohmann::ordered_json js_scaling = nlohmann::ordered_json::array();
  for (const ScalingPoint& p : scaling(c, runs, summaries)) {
    sc << p.dimension << "," << csv_text(p.solver) << "," << p.runs << "," << p.successes << ","
       << fmt(p.aRT_on(Axis::evaluations), 1) << "," << fmt(p.aRT_on(Axis::fitness_equivalent), 1)
       << "," << fmt(p.aRT_on(Axis::cpu_seconds), 5) << "\n";
    js_scaling.push_back({{"dimension", p.dimension}, {"solver", p.solver}, {"runs", p.runs},
                          {"successes", p.successes},
                          {"aRT_1pct", number_or_null(p.aRT_on(Axis::evaluations))},
                          {"aRT_1pct_fitness_equivalent", number_or_null(p.aRT_on(Axis::fitness_equivalent))},
                          {"aRT_1pct_cpu_seconds", number_or_null(p.aRT_on(Axis::cpu_seconds))}});
  }
  js["scaling"] = js_scaling;
  // What was lost: runs (with their worker process or rank) and ranks (their
  // run re-queued), from runs.jsonl and events.jsonl.
  nlohmann::ordered_json lost_runs = nlohmann::ordered_json::array(), events = nlohmann::ordered_json::array();
  for (const RunRecord& r : runs)
    if (is_lost(r))
      lost_runs.push_back({{"scenario", r.scenario}, {"solver", r.solver}, {"seed", r.seed}, {"status", r.status}});
  if (const std::optional<std::string> text =
          read_optional_input(dir / "events.jsonl", "events file", kMaxSideFileBytes)) {
    std::istringstream ev(*text);
    std::string line;
    while (std::getline(ev, line)) {
      if (line.empty()) continue;
      try {
        events.push_back(nlohmann::ordered_json::parse(line));
      } catch (const std::exception&) {
        // A line cut by a kill: what it said is lost, the rest is reported.
      }
    }
  }
  js["lost_runs"] = lost_runs;
  js["events"] = events;
  if (!lost_runs.empty() || !events.empty()) {
    md << "\n## Lost runs and ranks\n\n";
    if (!lost_runs.empty()) {
      md << lost_runs.size() << " runs have no result (counted as failed runs above):\n\n";
      for (const auto& l : lost_runs)
        md << "- " << l["scenario"].get<std::string>() << " / " << l["solver"].get<std::string>()
           << " / seed " << l["seed"].get<std::uint64_t>() << ": " << l["status"].get<std::string>() << "\n";
    }
    if (!events.empty()) {
      md << (lost_runs.empty() ? "" : "\n") << events.size() << " ranks were lost (events.jsonl):\n\n";
      for (const auto& e : events) {
        md << "- rank " << e.value("rank", -1) << ": " << e.value("why", std::string());
        if (e.contains("scenario"))
          md << "; its run " << e["scenario"].get<std::string>() << " / " << e["solver"].get<std::string>()
             << " / seed " << e["seed"].get<std::uint64_t>()
             << (e.value("requeued", false) ? " was re-queued" : " was recorded as lost");
        md << "\n";
      }
    }
  }
  write_atomic(dir / "summary.md", md.str());
  write_atomic(dir / "summary.csv", csv.str());
  write_atomic(dir / "summary.json", js.dump(2) + "\n");
  write_atomic(dir / "runs.csv", runs_csv(runs));
  write_atomic(dir / "ecdf.csv", ecdf.str());
  write_atomic(dir / "convergence.csv", conv.str());
  write_atomic(dir / "ecdf_aggregated.csv", agg.str());
  write_atomic(dir / "scaling.csv", sc.str());
}

}  // namespace armplan::bench
