#include "armplan/core/evaluation_log.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>

#include "util/clock.hpp"

namespace armplan {

const char* to_string(CallKind k) {
  switch (k) {
    case CallKind::fitness: return "fitness";
    case CallKind::penalized: return "penalized";
    case CallKind::smooth_value: return "smooth_value";
    case CallKind::smooth_derivatives: return "smooth_derivatives";
  }
  return "unknown";
}

void CallCounts::add(CallKind k) {
  switch (k) {
    case CallKind::fitness: ++fitness; break;
    case CallKind::penalized: ++penalized; break;
    case CallKind::smooth_value: ++smooth_value; break;
    case CallKind::smooth_derivatives: ++smooth_derivatives; break;
  }
}

EvaluationLog::EvaluationLog(long expected_calls)
    : expected_(static_cast<size_t>(std::clamp<long>(expected_calls, 0, 10'000'000)) + 16) {
  entries_.reserve(expected_);
}

long EvaluationLog::reserve(long n) {
  std::lock_guard<std::mutex> lock(mutex_);
  const long first = next_;
  next_ += n;
  return first;
}

void EvaluationLog::start(clockid_t cpu_clock) {
  std::lock_guard<std::mutex> lock(mutex_);
  timed_ = true;
  cpu_clock_ = cpu_clock;
  owner_ = std::this_thread::get_id();
  wall0_ = wall_seconds();
  cpu0_ = cpu_seconds(cpu_clock);
  knots_.assign(1, {0.0, 0.0});
}

long EvaluationLog::room() const {
  if (stop_ && stop_->load(std::memory_order_relaxed)) return 0;
  std::lock_guard<std::mutex> lock(mutex_);
  return limit_ > 0 ? std::max(0L, limit_ - next_) : LONG_MAX;
}

void EvaluationLog::put(long index, CallKind kind, Score score, const double* x,
                        std::shared_ptr<Point> point, double now) {
  std::lock_guard<std::mutex> lock(mutex_);
  counts_.add(kind);
  if (x && dimension_ > 0) {
    const size_t at = static_cast<size_t>(index) * dimension_;
    if (xs_.size() < at + dimension_) xs_.resize(std::max(at + dimension_, 2 * xs_.size()));
    std::memcpy(xs_.data() + at, x, sizeof(double) * dimension_);
  }
  double t = 0;
  if (timed_) {
    t = now - wall0_ - measurement_wall_;
    if (t - knots_.back().first >= 2e-3 &&
        (cpu_clock_ != CLOCK_THREAD_CPUTIME_ID || std::this_thread::get_id() == owner_))
      knots_.emplace_back(t, cpu_seconds(cpu_clock_) - cpu0_ - measurement_cpu_);
  }
  entries_.push_back({index, kind, score, t, std::move(point)});
}

namespace {

// CPU time at wall stamp t: linear between the knots (sorted by wall time),
// the last knot's CPU time beyond it.
double cpu_at(const std::vector<std::pair<double, double>>& knots, double t) {
  const auto hi = std::upper_bound(knots.begin(), knots.end(), t,
                                   [](double v, const auto& k) { return v < k.first; });
  if (hi == knots.end()) return knots.back().second;
  if (hi == knots.begin()) return hi->second;
  const auto lo = hi - 1;
  const double span = hi->first - lo->first;
  const double w = span > 0 ? (t - lo->first) / span : 1.0;
  return lo->second + w * (hi->second - lo->second);
}

}  // namespace

long EvaluationLog::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<long>(entries_.size());
}

CallCounts EvaluationLog::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

std::vector<LoggedCall> EvaluationLog::calls() const {
  std::vector<LoggedCall> out;
  out.reserve(entries_.size());
  for (const Entry& e : entries_) out.push_back({e.kind, e.score});
  return out;
}

void EvaluationLog::finalize(double end_wall, double end_cpu) {
  if (finalized_) return;
  const double w0 = wall_seconds(), c0 = thread_cpu_seconds();
  std::lock_guard<std::mutex> lock(mutex_);
  if (timed_) {
    // The run's end is the last knot; knots keep CPU time non-decreasing.
    if (end_wall > knots_.back().first) knots_.emplace_back(end_wall, end_cpu);
    for (size_t k = 1; k < knots_.size(); ++k)
      knots_[k].second = std::max(knots_[k].second, knots_[k - 1].second);
  }
  for (Entry& e : entries_) {
    e.time = timed_ ? std::max(0.0, cpu_at(knots_, e.time)) : 0.0;
    if (e.point) {
      if (!e.point->scored) {
        const double* x = x_at(e.index);
        e.point->score = x ? uncounted_score(*problem_, x) : Score{};
        e.point->scored = true;
      }
      e.score = e.point->score;
      e.point.reset();  // the point itself is no longer needed here
    }
  }
  std::sort(entries_.begin(), entries_.end(),
            [](const Entry& a, const Entry& b) { return a.index < b.index; });
  finalized_ = true;
  charge_ancestors(wall_seconds() - w0, thread_cpu_seconds() - c0);
}

void EvaluationLog::charge_ancestors(double wall, double cpu) const {
  for (EvaluationLog* p = parent_; p; p = p->parent_) {
    p->measurement_wall_ += wall;
    p->measurement_cpu_ += cpu;
  }
}

Score EvaluationLog::score(const double* x) {
  const double w0 = wall_seconds(), c0 = thread_cpu_seconds();
  const Score s = uncounted_score(*problem_, x);
  charge_ancestors(wall_seconds() - w0, thread_cpu_seconds() - c0);
  return s;
}

const double* EvaluationLog::x_at(long index) const {
  if (dimension_ <= 0 || xs_.size() < static_cast<size_t>(index + 1) * dimension_) return nullptr;
  return xs_.data() + static_cast<size_t>(index) * dimension_;
}

// In call order, the improvements of the best-so-far paper fitness (a few
// dozen a run) are checked on the dense grid; only those that pass make the
// history (a lower point that fails hides the passing ones above it until a
// passing one goes below it: never an unverified point counted).
const std::vector<HistoryPoint>& EvaluationLog::history() const {
  if (verified_) return history_;
  verified_ = true;
  const double w0 = wall_seconds(), c0 = thread_cpu_seconds();
  history_.clear();
  double raw = std::numeric_limits<double>::infinity(), best = raw;
  CallCounts running;
  for (const Entry& e : entries_) {
    running.add(e.kind);
    if (!(e.score.fitness < raw)) continue;
    raw = e.score.fitness;
    if (!(e.score.feasible && raw < best)) continue;
    if (!passes(e)) continue;
    best = raw;
    history_.push_back({e.index + 1, best, true, running, e.time});
  }
  charge_ancestors(wall_seconds() - w0, thread_cpu_seconds() - c0);
  return history_;
}

bool EvaluationLog::passes(const Entry& e) const {
  const double* x = x_at(e.index);
  return x && problem_->acceptable(x);
}

// The best verified point: every call below the best verified so far is
// checked in turn (only when a run is stopped at its budget); else the
// lowest paper fitness; else the first call.
std::vector<double> EvaluationLog::best_point() const {
  if (entries_.empty() || dimension_ <= 0) return {};
  const double w0 = wall_seconds(), c0 = thread_cpu_seconds();
  double best = std::numeric_limits<double>::infinity(), lowest = best;
  long best_index = -1, lowest_index = entries_.front().index;
  for (const Entry& e : entries_) {
    if (e.score.fitness < lowest) {
      lowest = e.score.fitness;
      lowest_index = e.index;
    }
    if (!(e.score.feasible && e.score.fitness < best)) continue;
    if (!passes(e)) continue;
    best = e.score.fitness;
    best_index = e.index;
  }
  const double* x = x_at(best_index >= 0 ? best_index : lowest_index);
  charge_ancestors(wall_seconds() - w0, thread_cpu_seconds() - c0);
  return x ? std::vector<double>(x, x + dimension_) : std::vector<double>{};
}

LogScope::LogScope(const Problem& problem, EvaluationLog& log)
    : problem_(problem), log_(log), previous_(problem.log_.load()) {
  log.problem_ = &problem;
  log.dimension_ = problem.dimension();
  // Room for the calls' points up to 100,000 calls (beyond, it grows).
  log.xs_.reserve(std::min<size_t>(log.expected_, 100'000) * static_cast<size_t>(log.dimension_));
  log.parent_ = previous_;
  // A view's first log nests in its owner's (a run on an exchange view
  // within a run on the problem: the hybrid's): the outer run's time then
  // leaves out this log's measurement too.
  for (const Problem* q = problem.charge_; q && !log.parent_; q = q->charge_)
    log.parent_ = q->log_.load();
  problem.log_.store(&log);
}

LogScope::~LogScope() { problem_.log_.store(previous_); }

}  // namespace armplan
