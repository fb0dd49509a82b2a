// The one interface every solver sees (cf. pagmo::problem and
// ceres::FirstOrderFunction): a box-bounded decision vector with
//  - the paper fitness f(x) for derivative-free solvers (may be +inf), and
//  - a smooth constrained form for gradient solvers: minimize F(x) subject to
//    c(x) <= 0 componentwise, with exact gradient and Jacobian.
//
// Every call is counted (atomic counters, EvalCounts) and, while a run is
// observed, logged at the moment it is made (include/armplan/core/evaluation_log.hpp, as
// COCO's logger does): the solver never reports its own evaluations.
// Implementations must be thread-safe for concurrent const calls. One run at
// a time per Problem object: the counters and the log see every caller.
#pragma once

#include <atomic>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace armplan {

class EvaluationLog;

struct EvalCounts {
  long fitness = 0;      // paper-fitness evaluations (plain or penalized)
  long objective = 0;    // smooth-form evaluations (every call has the objective)
  long gradient = 0;     // of which with the objective's gradient
  long constraints = 0;  // of which with the constraint vector
  long jacobian = 0;     // of which with the constraint Jacobian
  EvalCounts operator-(const EvalCounts& o) const {
    return {fitness - o.fitness, objective - o.objective, gradient - o.gradient,
            constraints - o.constraints, jacobian - o.jacobian};
  }
  EvalCounts operator+(const EvalCounts& o) const {
    return {fitness + o.fitness, objective + o.objective, gradient + o.gradient,
            constraints + o.constraints, jacobian + o.jacobian};
  }
  bool operator==(const EvalCounts&) const = default;
};

// The paper fitness of a point and whether the point is feasible by the
// fitness' own sampling (for the trajectory problem: no collision, final
// posture reachable, no torque over its limit at the criteria samples).
struct Score {
  double fitness = std::numeric_limits<double>::infinity();
  bool feasible = false;
};

class Problem {
 public:
  Problem() = default;
  Problem(const Problem&) = delete;
  Problem& operator=(const Problem&) = delete;
  virtual ~Problem() = default;

  virtual std::string name() const = 0;
  virtual int dimension() const = 0;
  virtual const std::vector<double>& lower() const = 0;
  virtual const std::vector<double>& upper() const = 0;
  // Number of inequality constraints c(x) <= 0 of the smooth form.
  virtual int num_constraints() const = 0;
  // Name of gene i (0-based) for messages; default "x[i]".
  virtual std::string gene_name(int i) const;

  // Paper fitness at x (dimension() values); +inf marks an infeasible point.
  double fitness(const double* x) const;
  double fitness(const std::vector<double>& x) const { return fitness(x.data()); }

  // The paper fitness of every point, evaluated on `threads` threads (workers.hpp)
  // and counted and logged in input order, so that counts, log and results
  // are the same for any number of threads (cf. pagmo's batch_fitness).
  // `kernel` simd: several points at once in SIMD registers where the
  // problem has such a kernel (TrajectoryProblem: 8 lanes on AVX-512, 4 on
  // AVX2), equal to the exact path to ~1e-15 relative but not bit for bit;
  // counted and logged the same way. Default: exact, point by point (the
  // bits of fitness()).
  enum class BatchKernel { exact, simd };
  std::vector<double> fitness_batch(const std::vector<std::vector<double>>& xs, int threads,
                                    BatchKernel kernel = BatchKernel::exact) const;

  // The paper fitness where it is finite; elsewhere a finite penalty, larger
  // than any finite fitness and graded towards feasibility where the problem
  // can say how far a point is from it. For solvers that cannot take +inf.
  // Counted as a fitness evaluation; `fitness` (may be null) receives the
  // paper fitness itself.
  double penalized_fitness(const double* x, double* fitness = nullptr) const;

  // Smooth form at x. `objective` must not be null; `gradient` (dimension()),
  // `constraints` (num_constraints()) and `jacobian` (num_constraints() x
  // dimension(), row major) may be null when not wanted. Logged as a
  // smooth-value call, or a smooth-derivative call when a gradient or a
  // Jacobian is asked for; the log scores the point by its paper fitness
  // later, uncounted and outside the run's time.
  void smooth(const double* x, double* objective, double* gradient, double* constraints,
              double* jacobian) const;

  // Whether x passes the problem's own trust check (for the trajectory
  // problem: verification (continuous time) of torque and clearance). Not an
  // evaluation: uncounted, and much dearer than one; solvers call it only to
  // choose between finished candidates. Default: every point passes.
  virtual bool acceptable(const double* x) const { return true; }

  EvalCounts counts() const {
    return {counts_.fitness.load(), counts_.objective.load(), counts_.gradient.load(),
            counts_.constraints.load(), counts_.jacobian.load()};
  }

 protected:
  virtual double evaluate_fitness(const double* x) const = 0;
  // Fitness and feasibility in one pass; default: feasible iff finite.
  virtual Score evaluate_score(const double* x) const;
  // Default: +inf becomes 1e6.
  virtual double evaluate_penalized(const double* x, Score* score) const;
  // The scores of `count` points at once for fitness_batch's simd kernel;
  // `lanes()` of them at a time. Default: evaluate_score of each, 1 lane.
  virtual int simd_lanes() const { return 1; }
  virtual void evaluate_scores(const double* const* xs, int count, Score* out) const;
  virtual void evaluate_smooth(const double* x, double* objective, double* gradient,
                               double* constraints, double* jacobian) const = 0;
  // Makes this problem a view of `owner` (exchange()): its evaluations are
  // counted and logged as `owner`'s too (and, if `owner` is a view, as its
  // owner's: up the chain). Set before any evaluation.
  void charge_to(const Problem& owner) { charge_ = &owner; }
  // A view's point x in the genes of the problem it is charged to (out: that
  // problem's dimension() values), for the logs observing that problem.
  // Default: the same genes.
  virtual void lift(const double* x, double* out) const;
  // The problem a view is charged to directly (null: not a view).
  const Problem* charged() const { return charge_; }
  // The end of the chain: the problem that is no view, of which this is one.
  const Problem& owner() const { return charge_ ? charge_->owner() : *this; }

 private:
  friend class EvaluationLog;
  friend class LogScope;
  friend class LogAccess;
  friend class PinnedGenes;  // evaluates its base problem's point, counted once (as the view's)
  friend Score uncounted_score(const Problem& problem, const double* x);
  struct Atomic {
    std::atomic<long> fitness{0}, objective{0}, gradient{0}, constraints{0}, jacobian{0};
  };
  mutable Atomic counts_;
  const Problem* charge_ = nullptr;  // what a view is charged to (charge_to)
  // Adds to the counters of this problem and of its owner.
  void count(long fitness, long objective, long gradient, long constraints, long jacobian) const;
  // The innermost log observing this problem (nested logs chain to their
  // parent); null when no run is observed.
  mutable std::atomic<EvaluationLog*> log_{nullptr};
};

// COCO's update-free evaluation: the score of x, not counted and not logged.
// For the measurement (the run wrapper, the log, reports), never for solvers.
Score uncounted_score(const Problem& problem, const double* x);

// Each gene of x outside its bounds (or not a number), as
// "gene 8 (t1) = 9 is outside its bounds [0.10000000000000001, 8]"; x has
// dimension() values. The one wording of the check, for a start point and a
// saved solution alike.
std::vector<std::string> bounds_violations(const Problem& problem, const std::vector<double>& x);

}  // namespace armplan
