#include "armplan/core/problem.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>

#include "util/clock.hpp"
#include "armplan/core/evaluation_log.hpp"
#include "util/numbers.hpp"
#include "util/workers.hpp"

namespace armplan {
namespace {

constexpr int kMaxDepth = 8;

// The logs observing a problem, innermost first, each with the first call
// number reserved in it.
struct Reservation {
  std::array<std::pair<EvaluationLog*, long>, kMaxDepth> logs{};
  int depth = 0;
  long granted = 0;                         // calls reserved (<= asked: a log's limit)
  const EvaluationLog* limiting = nullptr;  // the log that granted fewer
};

// Reserving in several logs at once, against their limits, is one step.
std::mutex& reservation_mutex() {
  static std::mutex m;
  return m;
}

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
  // Grants min(n, the room of every log) calls, or throws BudgetExhausted
  // for the log that has none left (nothing is reserved then).
  static Reservation reserve(const Problem& problem, long n) {
    Reservation r;
    for (const Problem* q = &problem; q; q = q->charge_)
      for (EvaluationLog* l = q->log_.load(); l; l = l->parent_) {
        if (std::any_of(r.logs.begin(), r.logs.begin() + r.depth,
                        [l](const auto& e) { return e.first == l; }))
          break;
        if (r.depth == kMaxDepth) throw std::logic_error("evaluation logs nested too deep");
        r.logs[r.depth++] = {l, 0};
      }
    r.granted = n;
    if (r.depth == 0) return r;
    std::lock_guard<std::mutex> lock(reservation_mutex());
    for (int k = 0; k < r.depth; ++k) {
      const long room = r.logs[k].first->room();
      if (room < r.granted) {
        r.granted = room;
        r.limiting = r.logs[k].first;
      }
    }
    if (r.granted <= 0) throw BudgetExhausted(r.limiting);
    for (int k = 0; k < r.depth; ++k) r.logs[k].second = r.logs[k].first->reserve(r.granted);
    return r;
  }
  // The call's time is read once for every log that observes it. `x`: the
  // call's point in `called`'s genes; each log gets it in its own problem's.
  static void put(const Reservation& r, long offset, CallKind kind, Score score,
                  const Problem& called, const double* x,
                  const std::shared_ptr<EvaluationLog::Point>& point) {
    const double now = wall_seconds();
    for (int k = 0; k < r.depth; ++k) {
      EvaluationLog* l = r.logs[k].first;
      if (l->problem_ == &called) {
        l->put(r.logs[k].second + offset, kind, score, x, point, now);
        continue;
      }
      std::vector<double> lifted = lift(called, x, l->problem_);
      l->put(r.logs[k].second + offset, kind, score, lifted.empty() ? nullptr : lifted.data(),
             point, now);
    }
  }
  // x in the genes of `target`, a problem `called` is charged to (up the
  // chain of views); empty if it is none.
  static std::vector<double> lift(const Problem& called, const double* x, const Problem* target) {
    std::vector<double> y(x, x + called.dimension());
    for (const Problem* q = &called; q->charge_; q = q->charge_) {
      std::vector<double> up(q->charge_->dimension());
      q->lift(y.data(), up.data());
      y = std::move(up);
      if (q->charge_ == target) return y;
    }
    return {};
  }
  static void batch(const Problem& p, const std::vector<std::vector<double>>& xs, int threads,
                    Problem::BatchKernel kernel, const Reservation& r, std::vector<double>& f);
  static std::shared_ptr<EvaluationLog::Point> point() {
    return std::make_shared<EvaluationLog::Point>();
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

void Problem::lift(const double* x, double* out) const {
  std::copy(x, x + dimension(), out);
}

double Problem::fitness(const double* x) const {
  const Reservation r = LogAccess::reserve(*this, 1);
  count(1, 0, 0, 0, 0);
  if (r.depth == 0) return evaluate_score(x).fitness;
  const Score s = sanitized(evaluate_score(x));
  LogAccess::put(r, 0, CallKind::fitness, s, *this, x, nullptr);
  return s.fitness;
}

double Problem::penalized_fitness(const double* x, double* fitness) const {
  const Reservation r = LogAccess::reserve(*this, 1);
  count(1, 0, 0, 0, 0);
  Score s;
  const double p = evaluate_penalized(x, &s);
  if (r.depth > 0) LogAccess::put(r, 0, CallKind::penalized, sanitized(s), *this, x, nullptr);
  if (fitness) *fitness = s.fitness;
  return p;
}

void Problem::evaluate_scores(const double* const* xs, int count, Score* out) const {
  for (int k = 0; k < count; ++k) out[k] = evaluate_score(xs[k]);
}

std::vector<double> Problem::fitness_batch(const std::vector<std::vector<double>>& xs,
                                           int threads, BatchKernel kernel) const {
  std::vector<double> f(xs.size());
  if (xs.empty()) return f;
  // A batch larger than a log's room: the points that fit, then the refusal.
  const Reservation r = LogAccess::reserve(*this, static_cast<long>(xs.size()));
  if (r.granted < static_cast<long>(xs.size())) {
    std::vector<std::vector<double>> head(xs.begin(), xs.begin() + r.granted);
    LogAccess::batch(*this, head, threads, kernel, r, f);
    throw BudgetExhausted(r.limiting);
  }
  LogAccess::batch(*this, xs, threads, kernel, r, f);
  return f;
}

// fitness_batch's points once reserved: their scores into f[0, xs.size()).
void LogAccess::batch(const Problem& p, const std::vector<std::vector<double>>& xs, int threads,
                      Problem::BatchKernel kernel, const Reservation& r, std::vector<double>& f) {
  const long count = static_cast<long>(xs.size());
  p.count(count, 0, 0, 0, 0);
  const bool log = r.depth > 0;
  auto one = [&](long i) {
    const Score s = sanitized(p.evaluate_score(xs[i].data()));
    if (log) LogAccess::put(r, i, CallKind::fitness, s, p, xs[i].data(), nullptr);
    f[i] = s.fitness;
  };
  // Each point's result goes to its own slot: the same for any thread count.
  const int lanes = kernel == Problem::BatchKernel::simd ? std::clamp(p.simd_lanes(), 1, 64) : 1;
  if (lanes == 1) {
    parallel_for(count, threads, 4, one);
    return;
  }
  // A SIMD kernel: one task per `lanes` points.
  const long tasks = (count + lanes - 1) / lanes;
  parallel_for(tasks, threads, 1, [&](long task) {
    const long first = task * lanes;
    const int m = static_cast<int>(std::min<long>(lanes, count - first));
    const double* ptrs[64] = {};
    Score scores[64];
    for (int l = 0; l < m; ++l) ptrs[l] = xs[first + l].data();
    p.evaluate_scores(ptrs, m, scores);
    for (int l = 0; l < m; ++l) {
      const Score sc = sanitized(scores[l]);
      if (log) LogAccess::put(r, first + l, CallKind::fitness, sc, p, ptrs[l], nullptr);
      f[first + l] = sc.fitness;
    }
  });
}

void Problem::smooth(const double* x, double* objective, double* gradient, double* constraints,
                     double* jacobian) const {
  const Reservation r = LogAccess::reserve(*this, 1);
  count(0, 1, gradient ? 1 : 0, constraints ? 1 : 0, jacobian ? 1 : 0);
  if (r.depth > 0) {
    const CallKind kind =
        gradient || jacobian ? CallKind::smooth_derivatives : CallKind::smooth_value;
    LogAccess::put(r, 0, kind, Score{}, *this, x, LogAccess::point());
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
