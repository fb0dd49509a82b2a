// The Optimizer interface (cf. ceres::GradientProblemSolver's Options and
// Summary): minimize a Problem from an optional start point within a budget
// of evaluations, with a seed; the result is data with a status enum, the
// best point, every evaluation count, wall time and the best-so-far history.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "problem/problem.hpp"

namespace armplan {

enum class Status {
  converged,         // the method's own stopping test was met
  budget_exhausted,  // the evaluation budget was used up
  stalled,           // no further progress possible (round-off, step too small)
  infeasible,        // finished, but the best point is infeasible (f = +inf)
  failed,            // the method failed; x is the best point seen, if any
};
const char* to_string(Status s);

struct HistoryPoint {
  long evaluations = 0;  // evaluations used so far (the solver's budget unit)
  double best = std::numeric_limits<double>::infinity();  // best paper fitness so far
  double mean = std::numeric_limits<double>::quiet_NaN();  // population mean, if any
};

struct RunOptions {
  std::optional<std::vector<double>> x0;  // start point (a previous stage's best)
  long budget = 0;                        // 0: the solver's default budget
  std::uint64_t seed = 1;
  int threads = 1;                        // for solvers that evaluate in parallel
  std::map<std::string, std::string> params;  // solver-specific settings
  // In a chain, a local stage after a stage that returns candidates is run
  // from each of the first `polish_top` distinct candidates (its budget split
  // evenly between them) and keeps the best result.
  int polish_top = 1;
};

struct Result {
  std::string solver;
  std::vector<double> x;  // best point found
  double f = std::numeric_limits<double>::infinity();  // its paper fitness
  Status status = Status::failed;
  std::string message;
  EvalCounts evaluations;  // what this run cost
  long budget = 0;         // the budget it was given
  double wall_time_s = 0;
  std::vector<HistoryPoint> history;
  // Distinct good points, best first (the GA's final population), for
  // multi-start refinement.
  std::vector<std::vector<double>> candidates;
  std::vector<Result> stages;  // for a chained run: one result per stage
};

class Optimizer {
 public:
  virtual ~Optimizer() = default;
  virtual std::string name() const = 0;
  // Budget when RunOptions::budget is 0.
  virtual long default_budget(const Problem& problem) const = 0;
  // Local refiners start from x0; a chain gives them a smaller budget share.
  virtual bool is_local() const { return false; }
  virtual Result minimize(const Problem& problem, const RunOptions& options) const = 0;
};

// Choosing between finished candidates: a point that passes the problem's
// verification (Problem::acceptable) beats one that does not; between equals,
// the lower paper fitness wins. Returns the index of the best (first on ties).
struct Candidate {
  const std::vector<double>* x;
  double f;
};
size_t pick_best(const Problem& problem, const std::vector<Candidate>& candidates);

// Looks up a solver-specific parameter, failing with an InputError that names
// the parameter and the value when it does not parse.
double param_number(const RunOptions& o, const std::string& key, double fallback);
long param_integer(const RunOptions& o, const std::string& key, long fallback);
std::string param_text(const RunOptions& o, const std::string& key, const std::string& fallback);

}  // namespace armplan
