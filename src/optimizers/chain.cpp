#include "armplan/optimizers/chain.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "util/numbers.hpp"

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
      const auto b = parse_integer(digits);
      if (!b || *b < 1 || *b > 1'000'000'000'000LL)
        throw InputError("--solver '" + spec + "': stage budget must be in [1, 1e12], got '" +
                         digits + "'");
      s.budget = static_cast<long>(*b);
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

namespace {

// A local solver run from each of several start points, keeping the best
// (verified first, then paper fitness); the budget is split evenly.
class MultiStart final : public Optimizer {
 public:
  MultiStart(const Optimizer& local, std::vector<std::vector<double>> starts)
      : local_(local), starts_(std::move(starts)) {}
  std::string name() const override { return local_.name(); }
  long default_budget(const Problem& p) const override {
    return local_.default_budget(p) * static_cast<long>(starts_.size());
  }
  bool is_local() const override { return true; }
  bool exchanges() const override { return false; }  // each start's run does
  ThreadSafety thread_safety() const override { return local_.thread_safety(); }
  bool portable() const override { return local_.portable(); }

 protected:
  Outcome run(const Problem& problem, const RunContext& ctx) const override {
    const int starts = static_cast<int>(starts_.size());
    RunOptions o;
    o.budget = std::max(1L, ctx.budget / starts);
    o.seed = ctx.seed;
    o.threads = ctx.threads;
    Outcome out;
    double best_f = INFINITY;
    std::string kept;
    for (int c = 0; c < starts; ++c) {
      o.x0 = starts_[c];
      Result one = local_.minimize(problem, o);
      if (out.x.empty() || pick_best(problem, {{&out.x, best_f}, {&one.x, one.f}}) == 1) {
        kept = "start " + std::to_string(c + 1) + ": " + one.message;
        out.x = one.x;
        best_f = one.f;
        out.status = one.status;
      }
      out.stages.push_back(std::move(one));
    }
    out.message = "polished the " + std::to_string(starts) + " best distinct candidates; kept " + kept;
    return out;
  }

 private:
  const Optimizer& local_;
  std::vector<std::vector<double>> starts_;
};

class Chain final : public Optimizer {
 public:
  Chain(std::string spec, std::vector<StageSpec> stages,
        std::vector<std::unique_ptr<Optimizer>> solvers)
      : spec_(std::move(spec)), stages_(std::move(stages)), solvers_(std::move(solvers)) {}
  std::string name() const override { return spec_; }
  long default_budget(const Problem& p) const override {
    long sum = 0;
    for (size_t k = 0; k < stages_.size(); ++k)
      sum += stages_[k].budget > 0 ? stages_[k].budget : solvers_[k]->default_budget(p);
    return sum;
  }
  bool is_local() const override {
    return std::all_of(solvers_.begin(), solvers_.end(), [](const auto& s) { return s->is_local(); });
  }
  bool exchanges() const override { return false; }  // each stage's run does
  bool portable() const override {
    for (const auto& st : solvers_)
      if (!st->portable()) return false;
    return true;
  }
  ThreadSafety thread_safety() const override {
    for (const auto& s : solvers_)
      if (s->thread_safety() == ThreadSafety::none) return ThreadSafety::none;
    return ThreadSafety::basic;
  }
  void check_problem(const Problem& problem) const override {
    for (const auto& s : solvers_) s->check_problem(problem);
  }

 protected:
  Outcome run(const Problem& problem, const RunContext& ctx) const override {
    const std::vector<long> budget = budgets(problem, ctx);
    Outcome out;
    std::vector<double> best_x = ctx.x0.value_or(std::vector<double>{});
    double best_f = INFINITY;
    std::vector<std::vector<double>> candidates;
    for (size_t k = 0; k < stages_.size(); ++k) {
      RunOptions o;
      o.budget = budget[k];
      o.seed = ctx.seed + 1000003ULL * k;  // distinct, reproducible streams
      o.threads = ctx.threads;
      o.polish_top = ctx.polish_top;
      if (!best_x.empty()) o.x0 = best_x;
      const int starts = std::min<int>(ctx.polish_top, static_cast<int>(candidates.size()));
      Result r;
      if (k > 0 && solvers_[k]->is_local() && starts > 1) {
        const MultiStart multi(*solvers_[k],
                               {candidates.begin(), candidates.begin() + starts});
        r = multi.minimize(problem, o);
      } else {
        r = solvers_[k]->minimize(problem, o);
      }
      r.solver = stages_[k].solver;
      r.params = solvers_[k]->params().listing();
      // The chain keeps the best point of all stages; the next stage starts
      // from it.
      if (best_x.empty() || pick_best(problem, {{&best_x, best_f}, {&r.x, r.f}}) == 1) {
        best_x = r.x;
        best_f = r.f;
      }
      if (!r.candidates.empty()) candidates = r.candidates;
      out.status = r.status;
      out.message = "stage " + std::to_string(k + 1) + " (" + r.solver + "): " + r.message;
      out.stages.push_back(std::move(r));
    }
    out.x = best_x;
    out.candidates = candidates;
    return out;
  }

 private:
  std::vector<long> budgets(const Problem& problem, const RunContext& ctx) const {
    std::vector<long> budget(stages_.size());
    long explicit_sum = 0;
    int open_local = 0, open_global = 0;
    for (size_t k = 0; k < stages_.size(); ++k) {
      budget[k] = stages_[k].budget;
      explicit_sum += budget[k];
      if (budget[k] == 0) (solvers_[k]->is_local() ? open_local : open_global)++;
    }
    if (ctx.budget_given && open_local + open_global > 0) {
      const long rest = ctx.budget - explicit_sum;
      if (rest < open_local + open_global)
        throw InputError("--budget " + std::to_string(ctx.budget) +
                         " leaves too little for the stages without a budget of '" + spec_ + "'");
      const long local_total = open_global == 0 ? rest : (open_local ? rest / 10 : 0);
      const long global_total = rest - local_total;
      for (size_t k = 0; k < stages_.size(); ++k)
        if (budget[k] == 0)
          budget[k] = solvers_[k]->is_local() ? std::max(1L, local_total / open_local)
                                              : std::max(1L, global_total / open_global);
    }
    for (size_t k = 0; k < stages_.size(); ++k)
      if (budget[k] == 0) budget[k] = solvers_[k]->default_budget(problem);
    return budget;
  }

  std::string spec_;
  std::vector<StageSpec> stages_;
  std::vector<std::unique_ptr<Optimizer>> solvers_;
};

bool declares(const Optimizer& s, const std::string& key) {
  for (const ParamSpec& p : s.parameters())
    if (p.accepts(key)) return true;
  return false;
}

}  // namespace

std::unique_ptr<Optimizer> make_solver(const Registry& registry, const std::string& spec,
                                       const std::map<std::string, std::string>& params) {
  const std::vector<StageSpec> stages = parse_chain(spec, registry);
  std::vector<std::unique_ptr<Optimizer>> solvers;
  for (const StageSpec& s : stages) solvers.push_back(registry.create(s.solver));
  // Each key to its stage(s).
  std::vector<std::map<std::string, std::string>> given(stages.size());
  for (const auto& [key, value] : params) {
    bool scoped = false;
    for (size_t k = 0; k < stages.size(); ++k) {
      const std::string& scope = stages[k].solver;
      if (key.size() > scope.size() + 1 && key.rfind(scope + ".", 0) == 0) {
        given[k][key.substr(scope.size() + 1)] = value;
        scoped = true;
      }
    }
    if (scoped) continue;
    if (stages.size() == 1) {  // the solver's own check names what is valid
      given[0][key] = value;
      continue;
    }
    std::set<std::string> owners;
    for (size_t k = 0; k < stages.size(); ++k)
      if (declares(*solvers[k], key)) owners.insert(stages[k].solver);
    const std::string what = "--param " + key + "=" + value + ": ";
    if (owners.empty()) {
      std::string valid;
      for (size_t k = 0; k < stages.size(); ++k) {
        std::string names;
        for (const ParamSpec& p : solvers[k]->parameters())
          names += (names.empty() ? "" : ", ") + p.name + (p.is_prefix() ? "NAME" : "");
        valid += (k ? "; " : "") + stages[k].solver + ": " + (names.empty() ? "none" : names);
      }
      throw InputError(what + "no stage of '" + spec + "' has this parameter (" + valid + ")");
    }
    if (owners.size() > 1) {
      std::string list, hint;
      for (const std::string& o : owners) {
        list += (list.empty() ? "" : " and ") + o;
        hint += (hint.empty() ? "" : " or ") + o + "." + key + "=" + value;
      }
      throw InputError(what + "ambiguous in '" + spec + "': declared by " + list + "; write " + hint);
    }
    for (size_t k = 0; k < stages.size(); ++k)
      if (stages[k].solver == *owners.begin()) given[k][key] = value;
  }
  for (size_t k = 0; k < stages.size(); ++k) solvers[k]->configure(given[k]);
  if (stages.size() == 1 && stages[0].budget == 0) return std::move(solvers[0]);
  return std::make_unique<Chain>(spec, stages, std::move(solvers));
}

Result run_spec(const Registry& registry, const std::string& spec, const Problem& problem,
                const RunOptions& options, const std::map<std::string, std::string>& params) {
  return make_solver(registry, spec, params)->minimize(problem, options);
}

}  // namespace armplan
