#include "problem/problem.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <stdexcept>

#include "problem/clock.hpp"
#include "problem/evaluation_log.hpp"
#include "problem/numbers.hpp"
#include "problem/workers.hpp"

namespace armplan {
namespace {

constexpr int kMaxDepth = 8;

// The logs observing a problem, innermost first, each with the first call
// number reserved in it.
struct Reservation {
  std::array<std::pair<EvaluationLog*, long>, kMaxDepth> logs{};
  int depth = 0;
};

Score sanitized(Score s) {
  if (std::isnan(s.fitness)) s = {std::numeric_limits<double>::infinity(), false};
  return s;
}

}  // namespace

// Reserving and putting go through the log's private interface.
class LogAccess {
 public:
  // Every log observing the call: `problem`'s (its log and that log's
  // parents) and, for a view, those observing the problems it is charged to
  // (Problem::charge_to, up the chain), each once (a run on a view nested
  // in a run on its owner: the view's log has the owner's as its parent).
  static Reservation reserve(const Problem& problem, long n) {
    Reservation r;
    for (const Problem* q = &problem; q; q = q->charge_)
      for (EvaluationLog* l = q->log_.load(); l; l = l->parent_) {
        if (std::any_of(r.logs.begin(), r.logs.begin() + r.depth,
                        [l](const auto& e) { return e.first == l; }))
          break;
        if (r.depth == kMaxDepth) throw std::logic_error("evaluation logs nested too deep");
        r.logs[r.depth++] = {l, l->reserve(n)};
      }
    return r;
  }
  // The call's time is read once for every log that observes it.
  static void put(const Reservation& r, long offset, CallKind kind, Score score,
                  const std::shared_ptr<EvaluationLog::Point>& point) {
    const double now = wall_seconds();
    for (int k = 0; k < r.depth; ++k)
      r.logs[k].first->put(r.logs[k].second + offset, kind, score, point, now);
  }
  static std::shared_ptr<EvaluationLog::Point> point(const double* x, int n) {
    auto p = std::make_shared<EvaluationLog::Point>();
    p->x.assign(x, x + n);
    return p;
  }
};

void Problem::count(long fitness, long objective, long gradient, long constraints,
                    long jacobian) const {
  for (const Problem* p = this; p; p = p->charge_) {
    if (fitness) p->counts_.fitness.fetch_add(fitness, std::memory_order_relaxed);
    if (objective) p->counts_.objective.fetch_add(objective, std::memory_order_relaxed);
    if (gradient) p->counts_.gradient.fetch_add(gradient, std::memory_order_relaxed);
    if (constraints) p->counts_.constraints.fetch_add(constraints, std::memory_order_relaxed);
    if (jacobian) p->counts_.jacobian.fetch_add(jacobian, std::memory_order_relaxed);
  }
}

std::string Problem::gene_name(int i) const { return "x[" + std::to_string(i) + "]"; }

Score Problem::evaluate_score(const double* x) const {
  const double f = evaluate_fitness(x);
  return {f, std::isfinite(f)};
}

double Problem::evaluate_penalized(const double* x, Score* score) const {
  *score = evaluate_score(x);
  return score->fitness < 1e300 ? score->fitness : 1e6;
}

double Problem::fitness(const double* x) const {
  count(1, 0, 0, 0, 0);
  const Reservation r = LogAccess::reserve(*this, 1);
  if (r.depth == 0) return evaluate_score(x).fitness;
  const Score s = sanitized(evaluate_score(x));
  LogAccess::put(r, 0, CallKind::fitness, s, nullptr);
  return s.fitness;
}

double Problem::penalized_fitness(const double* x, double* fitness) const {
  count(1, 0, 0, 0, 0);
  const Reservation r = LogAccess::reserve(*this, 1);
  Score s;
  const double p = evaluate_penalized(x, &s);
  if (r.depth > 0) LogAccess::put(r, 0, CallKind::penalized, sanitized(s), nullptr);
  if (fitness) *fitness = s.fitness;
  return p;
}

void Problem::evaluate_scores(const double* const* xs, int count, Score* out) const {
  for (int k = 0; k < count; ++k) out[k] = evaluate_score(xs[k]);
}

std::vector<double> Problem::fitness_batch(const std::vector<std::vector<double>>& xs,
                                           int threads, BatchKernel kernel) const {
  const long count = static_cast<long>(xs.size());
  std::vector<double> f(xs.size());
  if (count == 0) return f;
  this->count(count, 0, 0, 0, 0);
  const Reservation r = LogAccess::reserve(*this, count);
  const bool log = r.depth > 0;
  auto one = [&](long i) {
    const Score s = sanitized(evaluate_score(xs[i].data()));
    if (log) LogAccess::put(r, i, CallKind::fitness, s, nullptr);
    f[i] = s.fitness;
  };
  // Each point's result goes to its own slot: the same for any thread count.
  const int lanes = kernel == BatchKernel::simd ? std::clamp(simd_lanes(), 1, 64) : 1;
  if (lanes == 1) {
    parallel_for(count, threads, 4, one);
    return f;
  }
  // A SIMD kernel: one task per `lanes` points.
  const long tasks = (count + lanes - 1) / lanes;
  parallel_for(tasks, threads, 1, [&](long task) {
    const long first = task * lanes;
    const int m = static_cast<int>(std::min<long>(lanes, count - first));
    const double* ptrs[64] = {};
    Score scores[64];
    for (int l = 0; l < m; ++l) ptrs[l] = xs[first + l].data();
    evaluate_scores(ptrs, m, scores);
    for (int l = 0; l < m; ++l) {
      const Score sc = sanitized(scores[l]);
      if (log) LogAccess::put(r, first + l, CallKind::fitness, sc, nullptr);
      f[first + l] = sc.fitness;
    }
  });
  return f;
}

void Problem::smooth(const double* x, double* objective, double* gradient, double* constraints,
                     double* jacobian) const {
  count(0, 1, gradient ? 1 : 0, constraints ? 1 : 0, jacobian ? 1 : 0);
  const Reservation r = LogAccess::reserve(*this, 1);
  if (r.depth > 0) {
    const CallKind kind =
        gradient || jacobian ? CallKind::smooth_derivatives : CallKind::smooth_value;
    LogAccess::put(r, 0, kind, Score{}, LogAccess::point(x, dimension()));
  }
  evaluate_smooth(x, objective, gradient, constraints, jacobian);
}

Score uncounted_score(const Problem& problem, const double* x) {
  return sanitized(problem.evaluate_score(x));
}

std::vector<std::string> bounds_violations(const Problem& problem, const std::vector<double>& x) {
  std::vector<std::string> out;
  for (int i = 0; i < problem.dimension(); ++i) {
    const double lo = problem.lower()[i], hi = problem.upper()[i];
    if (!(x[i] >= lo && x[i] <= hi))
      out.push_back("gene " + std::to_string(i + 1) + " (" + problem.gene_name(i) + ") = " +
                    exact_text(x[i]) + " is outside its bounds [" + exact_text(lo) + ", " +
                    exact_text(hi) + "]");
  }
  return out;
}

}  // namespace armplan
