#include "armplan/optimizers/optimizer.hpp"

#include "armplan/core/capabilities.hpp"

#include <cmath>
#include <sstream>

#include "util/clock.hpp"

namespace armplan {

const char* to_string(Status s) {
  switch (s) {
    case Status::converged: return "converged";
    case Status::budget_exhausted: return "budget_exhausted";
    case Status::stalled: return "stalled";
    case Status::infeasible: return "infeasible";
    case Status::failed: return "failed";
  }
  return "unknown";
}

void Optimizer::configure(const std::map<std::string, std::string>& given) {
  Params p(name(), parameters(), given);
  check(p);
  params_ = std::move(p);
}

Params Optimizer::params() const {
  return params_ ? *params_ : Params(name(), parameters(), {});
}

namespace {

void check_start(const Problem& problem, const std::vector<double>& x0) {
  const int n = problem.dimension();
  if (static_cast<int>(x0.size()) != n)
    throw InputError("start point x0: expected " + std::to_string(n) + " genes, got " +
                     std::to_string(x0.size()));
  const std::vector<std::string> bad = bounds_violations(problem, x0);
  if (!bad.empty()) throw InputError("start point x0: " + bad.front());
}

}  // namespace

Result Optimizer::minimize(const Problem& problem, const RunOptions& o) const {
  if (o.x0) check_start(problem, *o.x0);
  if (o.budget < 0) throw InputError("budget: must be >= 1, got " + std::to_string(o.budget));
  RunContext ctx;
  ctx.x0 = o.x0;
  ctx.budget = o.budget > 0 ? o.budget : default_budget(problem);
  ctx.budget_given = o.budget > 0;
  ctx.seed = o.seed;
  ctx.threads = std::max(1, o.threads);
  ctx.polish_top = std::max(1, o.polish_top);
  ctx.exact_limits = o.exact_limits;

  EvaluationLog log(ctx.budget);
  log.limit(ctx.budget);  // a hard limit: the call after the last one allowed throws
  log.stop_when(o.stop);
  const EvalCounts before = problem.counts();
  // One thread: that thread's CPU time (other runs may share the process);
  // several: the process' (a run with threads owns its process).
  const bool own_thread = ctx.threads == 1;
  auto cpu = [&] { return own_thread ? thread_cpu_seconds() : process_cpu_seconds(); };
  Outcome out;
  double wall = 0, cpu_time = 0;
  bool stopped = false;  // a call past the budget was refused
  {
    LogScope scope(problem, log);
    ctx.used = [&log] { return log.size(); };
    ctx.calls = [&log] { return log.counts(); };
    log.start(own_thread ? CLOCK_THREAD_CPUTIME_ID : CLOCK_PROCESS_CPUTIME_ID);
    const double w0 = wall_seconds(), c0 = cpu();
    try {
      out = run(problem, ctx);
      if (exchanges() && (problem.counts() - before).constraints > 0)
        exchange_rounds(problem, ctx, out);
    } catch (const BudgetExhausted& e) {
      if (e.log() != &log) throw;  // an enclosing run's budget: that run stops
      stopped = true;
    }
    wall = wall_seconds() - w0;
    cpu_time = cpu() - c0;
  }
  // Measurement, outside the run's time: nested logs' scoring is taken out.
  wall -= log.measurement_seconds();
  cpu_time -= log.measurement_cpu_seconds();
  log.finalize(wall, cpu_time);
  if (stopped) {
    // The solver was stopped at its budget: its answer is the best point
    // it evaluated within it (the log's, by the history's rule), or the
    // answer it had before the refused call if that one is better.
    std::vector<double> seen = log.best_point();
    if (out.x.empty()) {
      out.x = std::move(seen);
    } else if (!seen.empty()) {
      const double f_out = log.score(out.x.data()).fitness, f_seen = log.score(seen.data()).fitness;
      if (pick_best(problem, {{&out.x, f_out}, {&seen, f_seen}}) == 1) out.x = std::move(seen);
    }
    out.status = Status::budget_exhausted;
    out.message += std::string(out.message.empty() ? "" : "; ") + "stopped at the budget of " +
                   std::to_string(ctx.budget) +
                   " calls: the answer is the best point evaluated within it";
  }

  Result r;
  r.solver = name();
  r.budget = ctx.budget;
  r.x = std::move(out.x);
  r.status = out.status;
  r.message = std::move(out.message);
  r.candidates = std::move(out.candidates);
  r.stages = std::move(out.stages);
  r.view = std::move(out.view);
  r.report = std::move(out.report);
  r.exchange = out.exchange;
  r.evaluations = problem.counts() - before;
  r.calls = log.counts();
  if (o.history) r.history = log.history();
  r.wall_time_s = std::max(0.0, wall);
  r.cpu_time_s = std::max(0.0, cpu_time);
  r.params = params().listing();
  if (r.x.empty()) throw std::logic_error("solver '" + name() + "' returned no point");
  if (static_cast<int>(r.x.size()) != problem.dimension())
    throw std::logic_error("solver '" + name() + "' returned a point of the wrong size");
  for (int i = 0; i < problem.dimension(); ++i)
    if (!(r.x[i] >= problem.lower()[i] && r.x[i] <= problem.upper()[i]))
      throw std::logic_error("solver '" + name() + "' returned gene " + std::to_string(i + 1) +
                             " outside its bounds");
  r.f = log.score(r.x.data()).fitness;
  // A run that ends on an infeasible point is `infeasible` unless its method
  // failed; a method that failed with a verified answer in hand stopped
  // short of its own test, its answer good: `stalled` (the message says why).
  if (!std::isfinite(r.f) && r.status != Status::failed) r.status = Status::infeasible;
  // (One dense check, only where its answer is used.)
  const bool verified = (r.status == Status::failed || o.history) && std::isfinite(r.f) &&
                        problem.acceptable(r.x.data());
  if (r.status == Status::failed && verified) r.status = Status::stalled;
  // A verified answer below the history's last point (a call no improvement
  // of the best-so-far, behind a lower one that failed verification; a
  // point the solver did not have evaluated) is the run's best at its end.
  if (o.history && verified && (r.history.empty() || r.f < r.history.back().best))
    r.history.push_back({r.calls.total(), r.f, true, r.calls, r.cpu_time_s});
  return r;
}

void Optimizer::exchange_rounds(const Problem& problem, const RunContext& ctx,
                                Outcome& out) const {
  std::vector<double> x = out.end.empty() ? out.x : out.end;
  if (x.empty()) return;
  // First rows where x fails the dense check, then, once it passes, where it
  // still exceeds a limit by less than the check's tolerance.
  const SemiInfinite* semi = capability<SemiInfinite>(problem);
  if (!semi) return;  // no constraints between the samples
  bool exact = problem.acceptable(x.data());
  if (exact && !ctx.exact_limits) return;
  std::unique_ptr<Problem> view = semi->exchange(x.data(), exact);
  if (!view) return;  // nothing between the samples to add
  // The best answer so far (verified first, then paper fitness: counted calls).
  std::vector<double> best = out.x;
  double best_f = problem.fitness(best.data());
  bool best_ok = std::isfinite(best_f) && problem.acceptable(best.data());
  const Problem* current = &problem;
  int round = 0, exact_rounds = 0, points = 0;
  bool passed = false;
  std::string last;
  while (ctx.used() < ctx.budget) {
    std::unique_ptr<Problem> next;
    if (round == 0) {
      next = std::move(view);
    } else {
      exact = exact || passed;
      if (exact && !ctx.exact_limits) break;
      const SemiInfinite* current_semi = capability<SemiInfinite>(*current);
      if (current_semi) next = current_semi->exchange(x.data(), exact);
    }
    if (!next) break;
    view = std::move(next);
    current = view.get();
    ++round;
    if (exact) ++exact_rounds;
    points = current->num_constraints() - problem.num_constraints();
    RunContext c = ctx;
    c.x0 = x;
    Outcome o = run(*current, c);
    if (o.x.empty()) break;
    x = o.end.empty() ? o.x : o.end;
    last = o.message;
    passed = problem.acceptable(x.data());  // one dense scan of the end a round
    // The round's answer: where its method ended, if verified (a solver may
    // answer with its start instead: Ipopt when the end is not better in
    // paper fitness), else what it answered.
    const bool at_end = passed || o.end.empty();
    const std::vector<double>& y = at_end ? x : o.x;
    const double f = problem.fitness(y.data());
    const bool ok = std::isfinite(f) && (at_end ? passed : problem.acceptable(y.data()));
    // An exact round's verified point replaces an earlier verified one even
    // at a higher fitness if the round's method converged: the earlier one
    // exceeded a limit between the samples (within the check's tolerance),
    // this one was made to keep it (a round stopped by the budget may end
    // anywhere).
    if ((exact && ok && best_ok && o.status == Status::converged && y != best) ||
        pick_best(problem, {{&best, best_f}, {&y, f}}) == 1) {
      best = y;
      best_f = f;
      best_ok = ok;
      out.status = o.status;
    }
  }
  if (round == 0) return;
  out.exchange = {round, exact_rounds, points, passed};
  out.view = std::move(view);
  out.x = best;
  out.message += "; exchange method: " + std::to_string(round) + " round" +
                 (round > 1 ? "s" : "") +
                 (exact_rounds > 0 ? " (" + std::to_string(exact_rounds) + " for the exact limits)" : "") +
                 ", " + std::to_string(points) +
                 " constraint rows added at the dense grid's worst points, " +
                 (passed ? "passes the dense check" : "still fails the dense check") +
                 " (last round: " + last + ")";
}

size_t pick_best(const Problem& problem, const std::vector<Candidate>& candidates) {
  size_t best = 0;
  bool best_ok = false;
  for (size_t k = 0; k < candidates.size(); ++k) {
    const Candidate& c = candidates[k];
    if (!c.x || c.x->empty()) continue;
    const bool ok = std::isfinite(c.f) && problem.acceptable(c.x->data());
    const Candidate& b = candidates[best];
    const bool b_empty = !b.x || b.x->empty();
    if (b_empty || (ok && !best_ok) || (ok == best_ok && c.f < b.f)) {
      best = k;
      best_ok = ok;
    }
  }
  return best;
}

}  // namespace armplan
