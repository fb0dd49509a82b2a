// The test problem of the solver tests: a Rosenbrock in a disk.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <optional>

#include "armplan/core/problem.hpp"
#include "armplan/optimizers/chain.hpp"
#include "armplan/solvers/solvers.hpp"

namespace armplan::testing_util {

// min (1 - x)^2 + 100 (y - x^2)^2  s.t.  x^2 + y^2 <= 2,  (x, y) in [-1.5, 1.5]^2.
// Optimum (1, 1), f = 0, the constraint active there. The fitness form is +inf
// outside the disk (beyond 1e-9), as the paper fitness is on collision.
class DiskRosenbrock : public Problem {
 public:
  explicit DiskRosenbrock(bool throw_inside = false) : throw_(throw_inside) {}
  // Every computation of the fitness, counted or not (the problem's
  // counters see only the counted ones).
  mutable std::atomic<long> computed{0};
  std::string name() const override { return "disk-rosenbrock"; }
  int dimension() const override { return 2; }
  const std::vector<double>& lower() const override { return lo_; }
  const std::vector<double>& upper() const override { return hi_; }
  int num_constraints() const override { return 1; }

 protected:
  double evaluate_fitness(const double* x) const override {
    if (throw_) throw std::runtime_error("boom from inside the fitness");
    ++computed;
    // Feasible within 1e-9, the tolerance the checks below use: penalty
    // methods end a hair outside the disk.
    return x[0] * x[0] + x[1] * x[1] <= 2 + 1e-9 ? f(x) : INFINITY;
  }
  void evaluate_smooth(const double* x, double* obj, double* g, double* c, double* J) const override {
    if (throw_) throw std::runtime_error("boom from inside the smooth form");
    *obj = f(x);
    if (g) {
      g[0] = -2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] * x[0]);
      g[1] = 200 * (x[1] - x[0] * x[0]);
    }
    if (c) c[0] = x[0] * x[0] + x[1] * x[1] - 2;
    if (J) {
      J[0] = 2 * x[0];
      J[1] = 2 * x[1];
    }
  }

 private:
  static double f(const double* x) {
    return (1 - x[0]) * (1 - x[0]) + 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]);
  }
  bool throw_;
  std::vector<double> lo_{-1.5, -1.5}, hi_{1.5, 1.5};
};

// One run of `solver` (a spec) on one thread.
inline Result solve(const std::string& solver, const Problem& p, long budget, std::uint64_t seed = 1,
                    std::optional<std::vector<double>> x0 = std::nullopt) {
  RunOptions o;
  o.budget = budget;
  o.seed = seed;
  o.threads = 1;
  o.x0 = x0;
  return run_spec(default_registry(), solver, p, o);
}

}  // namespace armplan::testing_util
