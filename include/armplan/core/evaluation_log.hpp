// The problem's own record of a run (COCO's logger): every counted call of a
// Problem while a LogScope is active is numbered at the moment it is made,
// with its kind and the paper fitness of its point. Solvers never see the
// log; the run wrapper (Optimizer::minimize) attaches one per run and builds
// the result's counts by kind and best-so-far history from it.
//
// - Fitness calls (plain or penalized) log the fitness they computed.
// - Smooth-form calls log their point; finalize() scores it with an
//   uncounted paper-fitness evaluation (uncounted_score), after the run's
//   clock has stopped: bookkeeping is never charged to the solver.
// - Problem::fitness_batch reserves consecutive numbers for its points, so a
//   batch is logged in input order whatever the number of threads.
// - Logs nest (a chain's log and each stage's): a call is logged in every
//   active log, numbered in each from its own start. A point is scored once,
//   whichever log finalizes first.
// - A log with a limit (limit(): the run's budget) refuses the call after
//   the last one it allows: that call throws BudgetExhausted before it is
//   counted or evaluated (a batch evaluates the points that fit, then
//   throws). The run that owns the log catches it (Optimizer::minimize).
// - Success is defined here, once: history() is the best-so-far of the
//   calls' paper fitness, each improvement checked after the run (uncounted)
//   on the problem's dense verification (Problem::acceptable); only those
//   that pass count. A point feasible at the fitness' samples only never
//   counts. For this (and best_point()) the log keeps every call's point:
//   8 bytes a gene a call (1.2 MB for the GA's 16,200 calls on 9 genes).
#pragma once

#include <cstdint>
#include <ctime>
#include <exception>
#include <atomic>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "armplan/core/problem.hpp"

namespace armplan {

enum class CallKind : std::uint8_t { fitness, penalized, smooth_value, smooth_derivatives };
const char* to_string(CallKind k);

// Calls by kind.
struct CallCounts {
  long fitness = 0, penalized = 0, smooth_value = 0, smooth_derivatives = 0;
  long total() const { return fitness + penalized + smooth_value + smooth_derivatives; }
  void add(CallKind k);
  bool operator==(const CallCounts&) const = default;
};

// One improvement of the verified best-so-far paper fitness, at the exact
// call that made it: `evaluations` is that call's number (1-based) in the
// log, `calls` the calls by kind up to and including it, `cpu_seconds` the
// run's CPU time when that call returned (see EvaluationLog::start).
struct HistoryPoint {
  long evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  bool feasible = false;  // the point passed the problem's dense verification
  CallCounts calls;
  double cpu_seconds = 0;
  // The same improvement: the time is a measurement, not part of its identity.
  bool operator==(const HistoryPoint& o) const {
    return evaluations == o.evaluations && best == o.best && feasible == o.feasible &&
           calls == o.calls;
  }
};

struct LoggedCall {
  CallKind kind = CallKind::fitness;
  Score score;  // paper fitness of the call's point (NaN counts as +inf)
};

class EvaluationLog;

// A counted call refused by a log's limit (EvaluationLog::limit): thrown by
// the Problem before the call is counted, caught by the run that owns `log`.
class BudgetExhausted : public std::exception {
 public:
  explicit BudgetExhausted(const EvaluationLog* log) : log_(log) {}
  const char* what() const noexcept override { return "the evaluation budget is used up"; }
  const EvaluationLog* log() const { return log_; }

 private:
  const EvaluationLog* log_;
};

class EvaluationLog {
 public:
  // `expected_calls`: room to make before the run (the budget), so that
  // logging does not reallocate while the solver runs.
  explicit EvaluationLog(long expected_calls = 0);
  EvaluationLog(const EvaluationLog&) = delete;
  EvaluationLog& operator=(const EvaluationLog&) = delete;

  // Starts the run's clocks: each call is stamped with the wall time since
  // start (steady clock, ~30 ns) less the measurement time charged so far,
  // and every >= 2 ms of wall time a knot (wall, CPU) is read from `cpu_clock`
  // (CLOCK_THREAD_CPUTIME_ID: only on the calling thread; a CPU clock read
  // costs ~1.6 us here, too much for every call). finalize() maps each call's
  // wall stamp to CPU time by linear interpolation between the knots.
  // Without start(), calls carry no time (cpu_seconds 0).
  void start(clockid_t cpu_clock);

  // At most `calls` counted calls (> 0; 0: no limit): the next one throws
  // BudgetExhausted. Set before the run.
  void limit(long calls) { limit_ = calls; }
  // When `flag` is set and true, every counted call is refused as past the
  // limit (BudgetExhausted): the run ends at its next call. Set before the
  // run; the flag outlives it.
  void stop_when(const std::atomic<bool>* flag) { stop_ = flag; }

  // Scores every smooth-form point not scored yet (uncounted) and puts the
  // calls in call order. Call once the run is over, outside its timing; the
  // time it takes is added to every enclosing log's measurement_seconds().
  // `end_wall`/`end_cpu`: the run's measured times (measurement taken out),
  // the last knot of the CPU map.
  void finalize(double end_wall = 0, double end_cpu = 0);

  // COCO's update-free evaluation of a run's answer: the score of x,
  // uncounted, its time added to every enclosing log's measurement time.
  Score score(const double* x);

  long size() const;                              // calls logged so far
  CallCounts counts() const;                      // by kind
  std::vector<LoggedCall> calls() const;          // after finalize(), in call order
  // After finalize(): the verified best-so-far (see the file's comment),
  // checked on the first call (a run whose caller keeps only its answer
  // never pays for the checks).
  const std::vector<HistoryPoint>& history() const;
  // After finalize(): the best point the log saw (verified, then the lowest
  // paper fitness, then the first call); empty when no call was logged. It
  // checks every call below the best verified so far: for a run stopped at
  // its budget, not for every run.
  std::vector<double> best_point() const;
  // Wall and CPU seconds spent scoring and finalizing nested logs while this
  // log was active: time the run wrapper leaves out of the solver's time.
  double measurement_seconds() const { return measurement_wall_; }
  double measurement_cpu_seconds() const { return measurement_cpu_; }

 private:
  friend class LogAccess;  // Problem's side (problem.cpp)
  friend class LogScope;
  // Calls this log can still take (LONG_MAX without a limit).
  long room() const;
  // A smooth call's score, shared by the logs that observe the call (a view's
  // points have the same paper fitness in every log's genes): scored once.
  struct Point {
    Score score;
    bool scored = false;
  };
  struct Entry {
    long index;
    CallKind kind;
    Score score;
    double time;                   // wall stamp; after finalize(), CPU seconds
    std::shared_ptr<Point> point;  // smooth calls: scored at finalize()
  };
  // Reserves `n` consecutive call numbers; returns the first (0-based).
  long reserve(long n);
  // `now`: wall_seconds() when the call returned.
  // `x`: the call's point (dimension() values of the log's problem).
  void put(long index, CallKind kind, Score score, const double* x, std::shared_ptr<Point> point,
           double now);

  void charge_ancestors(double wall, double cpu) const;
  const double* x_at(long index) const;  // the point of call `index` (0-based), or null
  bool passes(const Entry& e) const;  // the call's point passes the dense check
  const Problem* problem_ = nullptr;
  EvaluationLog* parent_ = nullptr;
  mutable std::mutex mutex_;
  long next_ = 0;
  CallCounts counts_;
  std::vector<Entry> entries_;  // in call order after finalize()
  size_t expected_ = 0;
  long limit_ = 0;
  const std::atomic<bool>* stop_ = nullptr;
  int dimension_ = 0;
  std::vector<double> xs_;                // each call's point, by call number
  mutable std::vector<HistoryPoint> history_;  // history(), on its first call
  mutable bool verified_ = false;
  bool finalized_ = false;
  double measurement_wall_ = 0, measurement_cpu_ = 0;
  // Clocks (start()): the knots (wall, CPU) of the wall-to-CPU map.
  bool timed_ = false;
  clockid_t cpu_clock_ = CLOCK_THREAD_CPUTIME_ID;
  std::thread::id owner_;
  double wall0_ = 0, cpu0_ = 0;
  std::vector<std::pair<double, double>> knots_;
};

// Observes `problem` with `log` for the scope's lifetime (nested scopes chain
// to the enclosing log). Not to be used by solvers.
class LogScope {
 public:
  LogScope(const Problem& problem, EvaluationLog& log);
  ~LogScope();
  LogScope(const LogScope&) = delete;
  LogScope& operator=(const LogScope&) = delete;

 private:
  const Problem& problem_;
  EvaluationLog& log_;
  EvaluationLog* previous_;  // the problem's log before (restored)
};

}  // namespace armplan
