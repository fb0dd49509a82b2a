#include "optimizers/chain.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "problem/scenario.hpp"

namespace armplan {

std::vector<StageSpec> parse_chain(const std::string& spec, const Registry& registry) {
  std::vector<StageSpec> stages;
  size_t start = 0;
  while (true) {
    const size_t end = spec.find('>', start);
    std::string part = spec.substr(start, end == std::string::npos ? std::string::npos
                                                                    : end - start);
    if (part.empty()) throw InputError("--solver '" + spec + "': empty stage in the chain");
    StageSpec s;
    const size_t colon = part.rfind(':');
    if (colon != std::string::npos && colon + 1 < part.size() &&
        std::all_of(part.begin() + colon + 1, part.end(), ::isdigit)) {
      const std::string digits = part.substr(colon + 1);
      s.budget = digits.size() > 12 ? -1 : std::stol(digits);
      if (s.budget < 1)
        throw InputError("--solver '" + spec + "': stage budget must be >= 1, got '" +
                         digits + "'");
      part = part.substr(0, colon);
    }
    s.solver = part;
    registry.create(s.solver);  // throws, listing the valid names
    stages.push_back(s);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return stages;
}

Result run_spec(const Registry& registry, const std::string& spec, const Problem& problem,
                const RunOptions& options) {
  const std::vector<StageSpec> stages = parse_chain(spec, registry);
  std::vector<std::unique_ptr<Optimizer>> solvers;
  for (const StageSpec& s : stages) solvers.push_back(registry.create(s.solver));
  if (stages.size() == 1) {
    RunOptions o = options;
    if (stages[0].budget > 0) o.budget = stages[0].budget;
    return solvers[0]->minimize(problem, o);
  }

  // Budgets.
  std::vector<long> budget(stages.size());
  long explicit_sum = 0;
  int open_local = 0, open_global = 0;
  for (size_t k = 0; k < stages.size(); ++k) {
    budget[k] = stages[k].budget;
    explicit_sum += budget[k];
    if (budget[k] == 0) (solvers[k]->is_local() ? open_local : open_global)++;
  }
  if (options.budget > 0 && open_local + open_global > 0) {
    const long rest = options.budget - explicit_sum;
    if (rest < open_local + open_global)
      throw InputError("--budget " + std::to_string(options.budget) +
                       " leaves too little for the stages without a budget of '" + spec + "'");
    const long local_total = open_global == 0 ? rest : (open_local ? rest / 10 : 0);
    const long global_total = rest - local_total;
    for (size_t k = 0; k < stages.size(); ++k)
      if (budget[k] == 0)
        budget[k] = solvers[k]->is_local() ? std::max(1L, local_total / open_local)
                                           : std::max(1L, global_total / open_global);
  }

  for (size_t k = 0; k < stages.size(); ++k)
    if (budget[k] == 0) budget[k] = solvers[k]->default_budget(problem);

  Result chain;
  chain.solver = spec;
  chain.x = options.x0 ? *options.x0 : std::vector<double>{};
  std::vector<double> start = chain.x;
  long offset = 0;
  for (size_t k = 0; k < stages.size(); ++k) {
    RunOptions o = options;
    o.budget = budget[k];
    o.seed = options.seed + 1000003ULL * k;  // distinct, reproducible streams
    if (!start.empty()) o.x0 = start;
    Result r;
    const std::vector<std::vector<double>>& cands = chain.candidates;
    const int starts = std::min<int>(options.polish_top, static_cast<int>(cands.size()));
    if (k > 0 && solvers[k]->is_local() && starts > 1) {
      // Multi-start polish of the previous stage's best distinct candidates.
      const auto s0 = std::chrono::steady_clock::now();
      o.budget = std::max(1L, budget[k] / starts);
      std::string kept;
      for (int c = 0; c < starts; ++c) {
        o.x0 = cands[c];
        Result one = solvers[k]->minimize(problem, o);
        r.evaluations = r.evaluations + one.evaluations;
        for (const HistoryPoint& h : one.history)
          r.history.push_back({h.evaluations + r.evaluations.fitness + r.evaluations.objective -
                                   one.evaluations.fitness - one.evaluations.objective,
                               std::min(h.best, r.f)});
        if (r.x.empty() || pick_best(problem, {{&r.x, r.f}, {&one.x, one.f}}) == 1) {
          kept = "start " + std::to_string(c + 1) + ": " + one.message;
          r.x = one.x;
          r.f = one.f;
          r.status = one.status;
        }
      }
      r.budget = o.budget * starts;
      r.message = "polished the " + std::to_string(starts) + " best distinct candidates; kept " + kept;
      r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
    } else {
      r = solvers[k]->minimize(problem, o);
    }
    r.solver = stages[k].solver;
    for (const HistoryPoint& h : r.history) {
      HistoryPoint p = h;
      p.evaluations += offset;
      p.best = std::min(p.best, chain.f);
      chain.history.push_back(p);
    }
    offset += r.evaluations.fitness + r.evaluations.objective;
    chain.evaluations = chain.evaluations + r.evaluations;
    chain.budget += r.budget;
    // The chain keeps the best point of all stages (verified first, then
    // paper fitness); the next stage starts from this stage's point unless
    // it lost to an earlier one.
    const bool took = chain.x.empty() || pick_best(problem, {{&chain.x, chain.f}, {&r.x, r.f}}) == 1;
    if (took) {
      chain.f = r.f;
      chain.x = r.x;
    }
    start = chain.x;
    if (!r.candidates.empty()) chain.candidates = r.candidates;
    chain.status = r.status;
    chain.message = "stage " + std::to_string(k + 1) + " (" + r.solver + "): " + r.message;
    chain.stages.push_back(std::move(r));
  }
  if (!std::isfinite(chain.f)) chain.status = Status::infeasible;
  // The sum of the stages' own times (an Ipopt stage leaves out its wait for
  // the process-wide Ipopt lock); the chain's choice between stages is not in it.
  for (const Result& st : chain.stages) chain.wall_time_s += st.wall_time_s;
  return chain;
}

}  // namespace armplan
