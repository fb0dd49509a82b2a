// Aggregates: pure functions from run records to tables and curves.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <tuple>

#include "armplan/bench/bench.hpp"
#include "util/hash.hpp"
#include "armplan/suite/suite.hpp"

namespace armplan::bench {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  const double w = pos - lo;
  if (w == 0 || std::isinf(v[lo]) || std::isinf(v[hi])) return w < 0.5 || lo == hi ? v[lo] : v[hi];
  return v[lo] * (1 - w) + v[hi] * w;
}

const char* to_string(Axis a) {
  switch (a) {
    case Axis::evaluations: return "evaluations";
    case Axis::fitness_equivalent: return "fitness_equivalent";
    case Axis::cpu_seconds: return "cpu_seconds";
  }
  return "unknown";
}

double fitness_equivalent(const CallCounts& c, const CostWeights& w) {
  return static_cast<double>(c.fitness + c.penalized) + w.smooth_value * c.smooth_value +
         w.smooth_derivatives * c.smooth_derivatives;
}

namespace {

double cost_at(const HistoryPoint& h, Axis axis, const CostWeights& w) {
  switch (axis) {
    case Axis::evaluations: return static_cast<double>(h.evaluations);
    case Axis::fitness_equivalent: return fitness_equivalent(h.calls, w);
    case Axis::cpu_seconds: return h.cpu_seconds;
  }
  return NAN;
}

}  // namespace

double run_cost(const RunRecord& r, Axis axis, const CostWeights& w) {
  switch (axis) {
    case Axis::evaluations: return static_cast<double>(r.evaluations);
    case Axis::fitness_equivalent: return fitness_equivalent(r.calls, w);
    case Axis::cpu_seconds:
      // Records written before the CPU stamps: no CPU axis.
      return !r.history.empty() && std::isnan(r.history.front().cpu_seconds) ? NAN : r.cpu_time_s;
  }
  return NAN;
}

std::optional<double> runtime(const RunRecord& r, double target, Axis axis, const CostWeights& w) {
  if (!r.feasible) return std::nullopt;
  for (const HistoryPoint& h : r.history)
    if (h.best <= target) return cost_at(h, axis, w);
  // A final point better than any recorded history (a solver that reports its
  // final point only) reaches the target at the end of the run.
  if (r.fitness <= target) return run_cost(r, axis, w);
  return std::nullopt;
}

double reference(const std::vector<RunRecord>& runs) {
  double best = kInf;
  for (const RunRecord& r : runs)
    if (r.feasible) best = std::min(best, r.fitness);
  return best;
}

double ranked_fitness(const RunRecord& r) { return r.feasible ? r.fitness : kInf; }

namespace {

// Each run's cost to a target (when reached) and in all, on one axis.
struct Runtimes {
  std::vector<char> hit;
  std::vector<double> to_target, total;
};
Runtimes runtimes(const std::vector<RunRecord>& runs, double target, Axis axis,
                  const CostWeights& w) {
  Runtimes t;
  for (const RunRecord& r : runs) {
    const auto rt = runtime(r, target, axis, w);
    t.hit.push_back(rt.has_value());
    t.to_target.push_back(rt.value_or(NAN));
    t.total.push_back(run_cost(r, axis, w));
  }
  return t;
}

// aRT of the runs picked by idx (with repetition), COCO's definition: the
// cost of all runs (to the target for the successful ones, in all for the
// others) over the number of successes.
double aRT_of(const Runtimes& t, const std::vector<int>& idx) {
  int succ = 0;
  double total = 0;
  for (int i : idx) {
    succ += t.hit[i];
    total += t.hit[i] ? t.to_target[i] : t.total[i];
  }
  return succ > 0 ? total / succ : kInf;
}

}  // namespace

SolverSummary summarize(const std::vector<RunRecord>& runs, double f_ref,
                        const std::vector<double>& eps, std::uint64_t seed,
                        const CostWeights& weights) {
  SolverSummary s;
  if (!runs.empty()) {
    s.scenario = runs.front().scenario;
    s.solver = runs.front().solver;
  }
  s.runs = static_cast<int>(runs.size());
  std::vector<double> f, times;
  for (const RunRecord& r : runs) {
    times.push_back(r.wall_time_s);
    if (r.feasible) f.push_back(r.fitness);
  }
  s.feasible = static_cast<int>(f.size());
  if (f.empty()) {
    s.best = s.median = s.mean = s.worst = s.stddev = NAN;
  } else {
    s.best = *std::min_element(f.begin(), f.end());
    s.worst = *std::max_element(f.begin(), f.end());
    s.median = median(f);
    s.mean = std::accumulate(f.begin(), f.end(), 0.0) / f.size();
    double ss = 0;
    for (double v : f) ss += (v - s.mean) * (v - s.mean);
    s.stddev = f.size() > 1 ? std::sqrt(ss / (f.size() - 1)) : 0.0;
  }
  s.median_time_s = median(times);
  const int n = static_cast<int>(runs.size());
  std::vector<int> everyone(n);
  std::iota(everyone.begin(), everyone.end(), 0);
  for (size_t k = 0; k < eps.size(); ++k) {
    const double target = f_ref * (1 + eps[k]);
    int succ = 0;
    for (const RunRecord& r : runs) succ += runtime(r, target, Axis::evaluations).has_value();
    s.successes.push_back(succ);
    for (Axis axis : kAxes) {
      const int a = static_cast<int>(axis);
      const Runtimes t = runtimes(runs, target, axis, weights);
      s.aRT[a].push_back(aRT_of(t, everyone));
      if (std::isnan(s.aRT[a].back()))  // no CPU stamps in these records
        s.aRT_ci[a].push_back({NAN, NAN});
      else if (n > 0)
        s.aRT_ci[a].push_back(bootstrap(n, [&](const std::vector<int>& idx) { return aRT_of(t, idx); },
                                        1000, seed + 1 + k + 64 * a));
    }
  }
  std::vector<double> all;
  for (const RunRecord& r : runs) all.push_back(ranked_fitness(r));
  if (n > 0) {
    s.median_all = median(all);
    s.median_ci = bootstrap(n, [&](const std::vector<int>& idx) {
      std::vector<double> v;
      for (int i : idx) v.push_back(all[i]);
      return median(v);
    }, 1000, seed);
  }
  return s;
}

std::vector<RunRecord> select(const Config& c, const std::vector<RunRecord>& all) {
  auto index = [](const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) - v.begin();
  };
  std::vector<RunRecord> runs;
  std::set<std::tuple<std::string, std::string, std::uint64_t>> seen;  // first record wins
  for (const RunRecord& r : all)
    if (index(c.scenarios, r.scenario) < static_cast<long>(c.scenarios.size()) &&
        index(c.solvers, r.solver) < static_cast<long>(c.solvers.size()) && r.seed >= 1 &&
        r.seed <= static_cast<std::uint64_t>(c.seeds) && r.budget == c.budget &&
        seen.insert({r.scenario, r.solver, r.seed}).second)
      runs.push_back(r);
  std::sort(runs.begin(), runs.end(), [&](const RunRecord& a, const RunRecord& b) {
    return std::make_tuple(index(c.scenarios, a.scenario), index(c.solvers, a.solver), a.seed) <
           std::make_tuple(index(c.scenarios, b.scenario), index(c.solvers, b.solver), b.seed);
  });
  return runs;
}

std::vector<RunRecord> of(const std::vector<RunRecord>& runs, const std::string& scenario,
                          const std::string& solver) {
  std::vector<RunRecord> out;
  for (const RunRecord& r : runs)
    if (r.scenario == scenario && (solver.empty() || r.solver == solver)) out.push_back(r);
  return out;
}

namespace {

// The best solver (lowest median over all runs, infeasible last; ties: the
// first in the configuration) and each other's Holm-adjusted rank-sum p
// against it.
void mark_significance(ScenarioSummary& out, const std::vector<RunRecord>& sr) {
  auto values = [&](const std::string& solver) {
    std::vector<double> v;
    for (const RunRecord& r : sr)
      if (r.solver == solver) v.push_back(ranked_fitness(r));
    return v;
  };
  int best = -1;
  for (int k = 0; k < static_cast<int>(out.solvers.size()); ++k) {
    const SolverSummary& s = out.solvers[k];
    if (s.runs == 0 || std::isnan(s.median_all)) continue;
    if (best < 0 || s.median_all < out.solvers[best].median_all) best = k;
  }
  if (best < 0 || !std::isfinite(out.solvers[best].median_all)) return;
  out.solvers[best].is_best = out.solvers[best].not_worse = true;
  const std::vector<double> b = values(out.solvers[best].solver);
  std::vector<int> others;
  std::vector<double> p;
  for (int k = 0; k < static_cast<int>(out.solvers.size()); ++k)
    if (k != best && out.solvers[k].runs > 0) {
      others.push_back(k);
      p.push_back(rank_sum(b, values(out.solvers[k].solver)).p);
    }
  const std::vector<double> adj = holm(p);
  for (size_t i = 0; i < others.size(); ++i) {
    SolverSummary& s = out.solvers[others[i]];
    s.p_vs_best = adj[i];
    s.not_worse = adj[i] >= 0.05;
  }
}

// Every pair of solvers with runs, in the configuration's order, with Holm's
// correction over all the pairs.
std::vector<PairTest> pairwise(const std::vector<std::string>& solvers,
                               const std::vector<RunRecord>& sr) {
  std::vector<std::pair<std::string, std::vector<double>>> v;
  for (const std::string& s : solvers) {
    std::vector<double> f;
    for (const RunRecord& r : sr)
      if (r.solver == s) f.push_back(ranked_fitness(r));
    if (!f.empty()) v.emplace_back(s, std::move(f));
  }
  std::vector<PairTest> out;
  std::vector<double> p;
  for (size_t i = 0; i < v.size(); ++i)
    for (size_t j = i + 1; j < v.size(); ++j) {
      const RankSum t = rank_sum(v[i].second, v[j].second);
      out.push_back({v[i].first, v[j].first, t.u, t.p, NAN});
      p.push_back(t.p);
    }
  const std::vector<double> adj = holm(p);
  for (size_t k = 0; k < out.size(); ++k) out[k].p_holm = adj[k];
  return out;
}

}  // namespace

ScenarioSummary summarize_scenario(const Config& c, const std::string& scenario,
                                   const std::vector<RunRecord>& runs) {
  const std::vector<RunRecord> sr = of(runs, scenario);
  ScenarioSummary out;
  out.scenario = scenario;
  out.f_ref = reference(sr);
  out.ref_from = "the best feasible run";
  if (c.reference_values.count(scenario)) {
    out.f_ref = c.reference_values.at(scenario);
    out.ref_from = "references";
  }
  for (const char* key : {"*", ""}) {
    const std::string k = *key ? key : scenario;
    if (c.refs.count(k)) {
      out.f_ref = c.refs.at(k);
      out.ref_from = "--ref";
    }
  }
  for (const std::string& solver : c.solvers) {
    const auto w = c.weights.find(scenario);
    SolverSummary s = summarize(of(sr, scenario, solver), out.f_ref, kTargetEps,
                                fnv1a(scenario + "\x1f" + solver),
                                w == c.weights.end() ? CostWeights{} : w->second);
    s.scenario = scenario;
    s.solver = solver;
    out.solvers.push_back(s);
  }
  mark_significance(out, sr);
  out.pairs = pairwise(c.solvers, sr);
  std::stable_sort(out.solvers.begin(), out.solvers.end(),
                   [](const SolverSummary& a, const SolverSummary& b) {
                     const double ma = std::isnan(a.median) ? kInf : a.median;
                     const double mb = std::isnan(b.median) ? kInf : b.median;
                     return ma < mb;
                   });
  return out;
}

Curves curves(const std::vector<RunRecord>& scenario_runs,
              const std::vector<std::string>& solvers, double f_ref) {
  long max_evals = 1;
  for (const RunRecord& r : scenario_runs) max_evals = std::max(max_evals, r.evaluations);
  Curves c;
  for (int k = 0; k <= 60; ++k) {
    const long e = static_cast<long>(std::llround(std::pow(double(max_evals), k / 60.0)));
    if (c.grid.empty() || e > c.grid.back()) c.grid.push_back(e);
  }
  std::vector<double> targets;
  for (int k = -15; k <= 0; ++k) targets.push_back(f_ref * (1 + std::pow(10.0, k / 5.0)));
  for (const std::string& solver : solvers) {
    std::vector<const RunRecord*> rr;
    for (const RunRecord& r : scenario_runs)
      if (r.solver == solver) rr.push_back(&r);
    if (rr.empty()) continue;
    std::vector<double> rts;  // -1: never
    for (const RunRecord* r : rr)
      for (double t : targets) rts.push_back(runtime(*r, t, Axis::evaluations).value_or(-1));
    Curves::Series s;
    s.solver = solver;
    for (long e : c.grid) {
      long hit = 0;
      for (double t : rts) hit += (t >= 0 && t <= static_cast<double>(e));
      s.ecdf.push_back(double(hit) / rts.size());
      std::vector<double> best;
      for (const RunRecord* r : rr) {
        // A run whose answer fails verification reaches nothing (runtime()).
        double b = kInf;
        if (r->feasible)
          for (const HistoryPoint& h : r->history)
            if (h.evaluations <= e) b = std::min(b, h.best);
        best.push_back(b);
      }
      s.q25.push_back(quantile(best, 0.25));
      s.median.push_back(quantile(best, 0.5));
      s.q75.push_back(quantile(best, 0.75));
    }
    c.series.push_back(std::move(s));
  }
  return c;
}

std::vector<CriteriaMedians> criteria_medians(const std::vector<RunRecord>& scenario_runs,
                                              const std::vector<std::string>& solvers) {
  std::vector<CriteriaMedians> out;
  for (const std::string& solver : solvers) {
    std::vector<double> t, q, c;
    for (const RunRecord& r : scenario_runs)
      if (r.solver == solver && r.feasible) {
        t.push_back(r.t_T);
        q.push_back(r.f_q);
        c.push_back(r.f_c);
      }
    if (!t.empty()) out.push_back({solver, median(t), median(q), median(c)});
  }
  return out;
}

std::string family_of(const std::string& scenario) {
  return is_suite_instance(scenario) ? scenario.substr(0, scenario.find('/')) : scenario;
}

namespace {

double f_ref_of(const std::vector<ScenarioSummary>& summaries, const std::string& scenario) {
  for (const ScenarioSummary& s : summaries)
    if (s.scenario == scenario) return s.f_ref;
  return kInf;
}

}  // namespace

std::vector<AggregatedEcdf> aggregated_ecdfs(const Config& c, const std::vector<RunRecord>& runs,
                                             const std::vector<ScenarioSummary>& summaries) {
  std::vector<std::string> groups;
  for (const std::string& s : c.scenarios)
    if (std::find(groups.begin(), groups.end(), family_of(s)) == groups.end())
      groups.push_back(family_of(s));
  groups.push_back("all");
  auto weights_of = [&](const std::string& s) {
    const auto it = c.weights.find(s);
    return it == c.weights.end() ? CostWeights{} : it->second;
  };
  std::vector<AggregatedEcdf> out;
  for (Axis axis : kAxes) {
    for (const std::string& group : groups) {
      AggregatedEcdf e;
      e.group = group;
      e.axis = axis;
      double top = 0;
      std::vector<const RunRecord*> in;
      for (const RunRecord& r : runs)
        if (group == "all" || family_of(r.scenario) == group) {
          in.push_back(&r);
          const double cost = run_cost(r, axis, weights_of(r.scenario));
          if (std::isnan(cost)) top = NAN;
          if (!std::isnan(top)) top = std::max(top, cost);
        }
      if (in.empty() || std::isnan(top)) continue;  // no runs, or no CPU stamps
      const double bottom = axis == Axis::cpu_seconds ? 1e-5 * top : 1.0;
      top = std::max(top, bottom);
      for (int k = 0; k <= 60; ++k) e.grid.push_back(bottom * std::pow(top / bottom, k / 60.0));
      for (const std::string& solver : c.solvers) {
        std::vector<double> rts;  // -1: never
        for (const RunRecord* r : in) {
          if (r->solver != solver) continue;
          const double f_ref = f_ref_of(summaries, r->scenario);
          for (int k = -15; k <= 0; ++k) {
            const double target = f_ref * (1 + std::pow(10.0, k / 5.0));
            rts.push_back(runtime(*r, target, axis, weights_of(r->scenario)).value_or(-1));
          }
        }
        if (rts.empty()) continue;
        std::vector<double> fr;
        for (double b : e.grid) {
          long hit = 0;
          for (double t : rts) hit += (t >= 0 && t <= b * (1 + 1e-12));
          fr.push_back(static_cast<double>(hit) / rts.size());
        }
        e.fractions.emplace_back(solver, std::move(fr));
      }
      out.push_back(std::move(e));
    }
  }
  return out;
}

namespace {

// Each scenario's ranks of its solvers with runs (ranked by median final
// fitness over all runs, infeasible last; ties share the mean rank), and the
// solvers in order of first appearance.
std::vector<std::map<std::string, double>> scenario_ranks(
    const std::vector<ScenarioSummary>& summaries, std::vector<std::string>* solvers) {
  std::vector<std::map<std::string, double>> ranks;
  for (const ScenarioSummary& s : summaries) {
    std::vector<std::pair<double, std::string>> v;
    for (const SolverSummary& x : s.solvers)
      if (x.runs > 0) v.emplace_back(std::isnan(x.median_all) ? kInf : x.median_all, x.solver);
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::map<std::string, double> r;
    for (size_t i = 0; i < v.size();) {
      size_t j = i;
      while (j < v.size() && v[j].first == v[i].first) ++j;
      for (size_t k = i; k < j; ++k) r[v[k].second] = 0.5 * (i + 1 + j);  // mean of i+1 .. j
      i = j;
    }
    for (const auto& x : s.solvers)
      if (r.count(x.solver) && std::find(solvers->begin(), solvers->end(), x.solver) == solvers->end())
        solvers->push_back(x.solver);
    ranks.push_back(std::move(r));
  }
  return ranks;
}

}  // namespace

std::vector<Rank> ranking(const std::vector<ScenarioSummary>& summaries, std::uint64_t seed) {
  std::vector<std::string> solvers;
  const std::vector<std::map<std::string, double>> ranks = scenario_ranks(summaries, &solvers);
  std::vector<Rank> out;
  const int n = static_cast<int>(ranks.size());
  for (const std::string& solver : solvers) {
    auto mean_over = [&](const std::vector<int>& idx) {
      double sum = 0;
      int count = 0;
      for (int i : idx)
        if (ranks[i].count(solver)) {
          sum += ranks[i].at(solver);
          ++count;
        }
      return count ? sum / count : NAN;
    };
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    Rank r;
    r.solver = solver;
    r.mean_rank = mean_over(all);
    for (const auto& m : ranks) r.scenarios += m.count(solver);
    r.ci = bootstrap(n, mean_over, 1000, seed);
    out.push_back(r);
  }
  std::stable_sort(out.begin(), out.end(), [](const Rank& a, const Rank& b) { return a.mean_rank < b.mean_rank; });
  return out;
}

Headline headline(const std::vector<ScenarioSummary>& summaries, std::uint64_t seed) {
  Headline h;
  const std::vector<Rank> ranks = ranking(summaries, seed);
  if (ranks.size() < 2) return h;
  h.winner = ranks[0].solver;
  h.runner_up = ranks[1].solver;
  std::vector<std::string> solvers;
  const auto per = scenario_ranks(summaries, &solvers);
  // Per scenario where both ran: rank gap and fitness ratio.
  std::vector<double> gap, ratio;
  for (size_t i = 0; i < summaries.size(); ++i) {
    if (!per[i].count(h.winner) || !per[i].count(h.runner_up)) continue;
    gap.push_back(per[i].at(h.runner_up) - per[i].at(h.winner));
    double w = NAN, r = NAN;
    for (const SolverSummary& x : summaries[i].solvers) {
      if (x.solver == h.winner) {
        w = x.median_all;
        h.best += x.is_best;
        h.not_worse += x.not_worse;
      }
      if (x.solver == h.runner_up) r = x.median_all;
    }
    ratio.push_back(std::isinf(w) && std::isinf(r) ? 1.0 : r / w);
    ++h.scenarios;
  }
  const int n = static_cast<int>(gap.size());
  if (n == 0) return h;
  auto mean_of = [](const std::vector<double>& v, const std::vector<int>& idx) {
    double s = 0;
    for (int i : idx) s += v[i];
    return s / idx.size();
  };
  auto median_of = [](const std::vector<double>& v, const std::vector<int>& idx) {
    std::vector<double> x;
    for (int i : idx) x.push_back(v[i]);
    return median(x);
  };
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  h.rank_gap = mean_of(gap, all);
  h.rank_gap_ci = bootstrap(n, [&](const std::vector<int>& idx) { return mean_of(gap, idx); }, 1000, seed);
  h.tie = !(h.rank_gap_ci.lower > 0);
  h.fitness_ratio = median_of(ratio, all);
  h.fitness_ratio_ci =
      bootstrap(n, [&](const std::vector<int>& idx) { return median_of(ratio, idx); }, 1000, seed + 1);
  return h;
}

std::vector<ScalingPoint> scaling(const Config& c, const std::vector<RunRecord>& runs,
                                  const std::vector<ScenarioSummary>& summaries, double eps) {
  // A scenario's dimension: the genes of its runs (a run lost with its worker
  // process has no point).
  std::map<std::string, int> dim;
  for (const RunRecord& r : runs)
    if (!r.x.empty()) dim[r.scenario] = static_cast<int>(r.x.size());
  std::map<int, std::map<std::string, ScalingPoint>> by;
  for (const RunRecord& r : runs) {
    if (!dim.count(r.scenario)) continue;
    const int d = dim.at(r.scenario);
    ScalingPoint& p = by[d][r.solver];
    p.dimension = d;
    p.solver = r.solver;
    ++p.runs;
    const auto w = c.weights.find(r.scenario);
    const CostWeights weights = w == c.weights.end() ? CostWeights{} : w->second;
    const double target = f_ref_of(summaries, r.scenario) * (1 + eps);
    p.successes += runtime(r, target, Axis::evaluations).has_value();
    for (Axis axis : kAxes) {  // the totals for now
      const auto t = runtime(r, target, axis, weights);
      p.aRT[static_cast<int>(axis)] += t ? *t : run_cost(r, axis, weights);
    }
  }
  std::vector<ScalingPoint> out;
  for (auto& [d, per] : by)
    for (const std::string& solver : c.solvers) {
      if (!per.count(solver)) continue;
      ScalingPoint p = per.at(solver);
      for (double& a : p.aRT) a = p.successes > 0 ? a / p.successes : kInf;
      out.push_back(p);
    }
  return out;
}

}  // namespace armplan::bench
