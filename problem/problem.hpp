// The one interface every solver sees (cf. pagmo::problem and
// ceres::FirstOrderFunction): a box-bounded decision vector with
//  - the paper fitness f(x) for derivative-free solvers (may be +inf), and
//  - a smooth constrained form for gradient solvers: minimize F(x) subject to
//    c(x) <= 0 componentwise, with exact gradient and Jacobian.
// Every call is counted. Implementations must be thread-safe for concurrent
// const calls; the counters are atomic.
#pragma once

#include <atomic>
#include <string>
#include <vector>

namespace armplan {

struct EvalCounts {
  long fitness = 0;      // paper-fitness evaluations
  long objective = 0;    // smooth-objective values
  long gradient = 0;     // smooth-objective gradients
  long constraints = 0;  // constraint-vector values
  long jacobian = 0;     // constraint Jacobians
  EvalCounts operator-(const EvalCounts& o) const {
    return {fitness - o.fitness, objective - o.objective, gradient - o.gradient,
            constraints - o.constraints, jacobian - o.jacobian};
  }
  EvalCounts operator+(const EvalCounts& o) const {
    return {fitness + o.fitness, objective + o.objective, gradient + o.gradient,
            constraints + o.constraints, jacobian + o.jacobian};
  }
};

class Problem {
 public:
  virtual ~Problem() = default;

  virtual std::string name() const = 0;
  virtual int dimension() const = 0;
  virtual const std::vector<double>& lower() const = 0;
  virtual const std::vector<double>& upper() const = 0;
  // Number of inequality constraints c(x) <= 0 of the smooth form.
  virtual int num_constraints() const = 0;

  // Paper fitness at x (dimension() values); +inf marks an infeasible point.
  double fitness(const double* x) const {
    counts_.fitness.fetch_add(1, std::memory_order_relaxed);
    return evaluate_fitness(x);
  }
  double fitness(const std::vector<double>& x) const { return fitness(x.data()); }

  // The paper fitness where it is finite; elsewhere a finite penalty, larger
  // than any finite fitness and graded towards feasibility where the problem
  // can say how far a point is from it. For solvers that cannot take +inf.
  // Counted as a fitness evaluation; `fitness` (may be null) receives the
  // paper fitness itself.
  double penalized_fitness(const double* x, double* fitness = nullptr) const {
    counts_.fitness.fetch_add(1, std::memory_order_relaxed);
    double f;
    const double p = evaluate_penalized(x, &f);
    if (fitness) *fitness = f;
    return p;
  }

  // Smooth form at x. `objective` must not be null; `gradient` (dimension()),
  // `constraints` (num_constraints()) and `jacobian` (num_constraints() x
  // dimension(), row major) may be null when not wanted.
  void smooth(const double* x, double* objective, double* gradient, double* constraints,
              double* jacobian) const {
    counts_.objective.fetch_add(1, std::memory_order_relaxed);
    if (gradient) counts_.gradient.fetch_add(1, std::memory_order_relaxed);
    if (constraints) counts_.constraints.fetch_add(1, std::memory_order_relaxed);
    if (jacobian) counts_.jacobian.fetch_add(1, std::memory_order_relaxed);
    evaluate_smooth(x, objective, gradient, constraints, jacobian);
  }

  // Whether x passes the problem's own trust check (for the trajectory
  // problem: the dense-grid verification of torque and clearance). Not an
  // evaluation: uncounted, and much dearer than one; solvers call it only to
  // choose between finished candidates. Default: every point passes.
  virtual bool acceptable(const double* x) const { return true; }

  EvalCounts counts() const {
    return {counts_.fitness.load(), counts_.objective.load(), counts_.gradient.load(),
            counts_.constraints.load(), counts_.jacobian.load()};
  }

 protected:
  virtual double evaluate_fitness(const double* x) const = 0;
  // Default: +inf becomes 1e6.
  virtual double evaluate_penalized(const double* x, double* fitness) const {
    *fitness = evaluate_fitness(x);
    return *fitness < 1e300 ? *fitness : 1e6;
  }
  virtual void evaluate_smooth(const double* x, double* objective, double* gradient,
                               double* constraints, double* jacobian) const = 0;

 private:
  struct Atomic {
    std::atomic<long> fitness{0}, objective{0}, gradient{0}, constraints{0}, jacobian{0};
  };
  mutable Atomic counts_;
};

}  // namespace armplan
