// The Optimizer interface (cf. ceres::GradientProblemSolver::Solve and
// pagmo::algorithm): minimize a Problem from an optional start point within a
// budget of problem calls, with a seed; the result is data with a status
// enum, the best point, every evaluation count, wall and CPU time and the
// best-so-far history.
//
// minimize() is the one non-virtual entry point. It does, for every solver,
// what a solver must not do itself: checks the start point (size, bounds:
// an error naming the gene), resolves the budget, attaches an evaluation log
// to the problem (include/armplan/core/evaluation_log.hpp), times the run, calls the
// solver's run() (for a local solver of the smooth form's constraints whose
// answer fails the problem's dense check, again on the problem's exchange()
// views, from the answer, within the same budget: the exchange method for
// semi-infinite constraints, SemiInfinite::exchange), and fills the result from
// the log: counts by kind,
// history at the exact call of each improvement, f (the paper fitness of x,
// scored uncounted), `infeasible` when f is not finite. Solvers implement
// run() and declare their parameters and their thread safety.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armplan/optimizers/params.hpp"
#include "armplan/core/evaluation_log.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/core/problem.hpp"

namespace armplan {

enum class Status {
  converged,         // the method's own stopping test was met
  budget_exhausted,  // the evaluation budget was used up
  stalled,           // no further progress possible (round-off, step too small)
  infeasible,        // finished, but the best point is infeasible (f = +inf)
  failed,            // the method failed and x, the best point seen, if any,
                     // fails verification (a failed method whose x passes it
                     // is `stalled`)
};
const char* to_string(Status s);

// cf. pagmo::thread_safety. `basic`: runs of this solver (on distinct
// problems) may go on concurrently in one process. `none`: at most one run
// of it at a time in a process (Ipopt with Debian's sequential MUMPS); the
// caller schedules it so (armplan bench does).
enum class ThreadSafety { none, basic };

struct RunOptions {
  std::optional<std::vector<double>> x0;  // start point (a previous stage's best)
  long budget = 0;                        // problem calls; 0: the solver's default
  std::uint64_t seed = 1;
  int threads = 1;                        // for solvers that evaluate in parallel
  // In a chain, a local stage after a stage that returns candidates is run
  // from each of the first `polish_top` distinct candidates (its budget split
  // evenly between them) and keeps the best result.
  int polish_top = 1;
  // The exchange method's exact rounds (Optimizer::minimize): off for a
  // screening run whose answer another solver polishes (the hybrid's SLSQP
  // runs), where they would spend calls on a precision the polish redoes.
  bool exact_limits = true;
  // Whether the result carries the run's history (the verified best-so-far,
  // whose improvements are each checked on the dense grid): off for a run
  // whose caller keeps only its answer (a chain's or the hybrid's stages).
  bool history = true;
  // When set and true: the run's next problem call is refused as past its
  // budget, so the run ends at once with what it had (a bench stopped by
  // Ctrl-C discards such a run; --resume runs it again).
  const std::atomic<bool>* stop = nullptr;
};

// What a solver says of its run beyond the Result's fields, as data (the
// hybrid's stage records: HybridRecord, armplan/optimizers/hybrid.hpp);
// Result::message is rendered from it where a solver has one. Read it with
// dynamic_cast to the solver's record type.
struct SolverReport {
  virtual ~SolverReport() = default;
};

// What the exchange method did in a run (Optimizer::minimize; rounds 0: it
// did not run).
struct ExchangeRecord {
  int rounds = 0;        // solver runs on views with rows added between the samples
  int exact_rounds = 0;  // of them, for the limits themselves (beyond 1e-5)
  int rows_added = 0;    // constraint rows of the last view beyond the problem's
  bool passed = false;   // the last round's end passes the dense check
};

struct Result {
  std::string solver;
  std::vector<double> x;  // the solver's answer
  double f = std::numeric_limits<double>::infinity();  // its paper fitness
  Status status = Status::failed;
  std::string message;
  EvalCounts evaluations;  // what this run cost, by the problem's own counters
  CallCounts calls;        // the same calls by kind, from the evaluation log
  long budget = 0;         // the budget it was given
  double wall_time_s = 0;  // the run's time, without the log's scoring
  double cpu_time_s = 0;   // CPU time of the run (its threads), likewise
  std::vector<HistoryPoint> history;  // from the log: each improvement at its call
                                      // (empty when RunOptions::history is off)
  std::vector<std::pair<std::string, std::string>> params;  // the values used
  // Distinct good points, best first (the GA's archive), for multi-start
  // refinement.
  std::vector<std::vector<double>> candidates;
  std::vector<Result> stages;  // for a chained run: one result per stage
  // The exchange method's last view (its rows added between the samples,
  // SemiInfinite::exchange), null if the run made none: for a later run on
  // problem.with_rows_of (the hybrid shares its runs' rows). It is charged
  // to the problem the run was given: use it only while that lives.
  std::shared_ptr<const Problem> view;
  std::shared_ptr<const SolverReport> report;  // the solver's own record, if any
  ExchangeRecord exchange;
};

// What a solver's run() hands back; minimize() makes the Result of it.
struct Outcome {
  std::vector<double> x;
  // Where the method itself ended when x is another point (a solver that
  // keeps its verified start over an end point that fails verification):
  // the exchange method goes on from here. Empty: x.
  std::vector<double> end;
  Status status = Status::failed;
  std::string message;
  std::vector<std::vector<double>> candidates;
  std::vector<Result> stages;
  std::shared_ptr<const Problem> view;  // Result::view
  std::shared_ptr<const SolverReport> report;  // Result::report
  ExchangeRecord exchange;                      // Result::exchange (set by minimize)
};

// What a solver's run() is given: the checked options and the number of
// problem calls made so far in this run (for stopping at the budget).
struct RunContext {
  std::optional<std::vector<double>> x0;  // within the bounds
  long budget = 0;                        // resolved (> 0)
  bool budget_given = false;              // false: `budget` is default_budget()
  std::uint64_t seed = 1;
  int threads = 1;
  int polish_top = 1;
  bool exact_limits = true;
  std::function<long()> used;
  std::function<CallCounts()> calls;  // the calls so far by kind (their sum is used())
};

class Optimizer {
 public:
  virtual ~Optimizer() = default;
  virtual std::string name() const = 0;
  // Budget when RunOptions::budget is 0.
  virtual long default_budget(const Problem& problem) const = 0;
  // Local refiners start from x0; a chain gives them a smaller budget share.
  virtual bool is_local() const { return false; }
  // Whether minimize() runs the exchange method after this solver's run
  // (below): local solvers, but not the wrappers that run one (a chain, a
  // multi-start), whose local runs do it themselves.
  virtual bool exchanges() const { return is_local(); }
  virtual ThreadSafety thread_safety() const { return ThreadSafety::basic; }
  // Whether a fresh armplan process can make this solver from its name: a
  // bench may then run it in a worker process (src/runner/runner.cpp). False for
  // a solver that lives in its caller only (a Python callable).
  virtual bool portable() const { return true; }
  // The declared parameters (their defaults are the values used unless set).
  virtual std::vector<ParamSpec> parameters() const { return {}; }

  // Sets parameters from KEY=VALUE text, checked against parameters() and
  // then by check(); throws InputError naming the solver, key and value.
  // Keys not given keep their defaults.
  void configure(const std::map<std::string, std::string>& given);
  // The configured values (the defaults before configure()).
  Params params() const;

  Result minimize(const Problem& problem, const RunOptions& options) const;
  // Whether the solver can run on this problem at all (the backend's limits
  // on dimension, constraints, its build); throws InputError naming the
  // solver. `solve` and `bench` call it for every problem before any run.
  virtual void check_problem(const Problem& problem) const {}

 protected:
  virtual Outcome run(const Problem& problem, const RunContext& context) const = 0;
  // Backend checks of the configured values beyond type and range (e.g.
  // Ipopt's own option check); throw InputError.
  virtual void check(const Params& params) const {}

 private:
  // The exchange method after run() (see minimize()): while the budget
  // lasts, run() again on problem.exchange(x, exact) from the last round's
  // end x: first until x passes the problem's dense check (exact false), then
  // (RunOptions::exact_limits) until it keeps the limits themselves (exact
  // true). `out` gets the best answer of all rounds (verified first, then
  // paper fitness, except that the verified answer of an exact round whose
  // method converged beats the verified answers before it) and a message
  // saying what was done.
  void exchange_rounds(const Problem& problem, const RunContext& ctx, Outcome& out) const;
  std::optional<Params> params_;
};

// Choosing between finished candidates: a point that passes the problem's
// verification (Problem::acceptable) beats one that does not; between equals,
// the lower paper fitness wins. Returns the index of the best (first on ties).
struct Candidate {
  const std::vector<double>* x;
  double f;
};
size_t pick_best(const Problem& problem, const std::vector<Candidate>& candidates);

}  // namespace armplan
