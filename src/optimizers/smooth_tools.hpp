// Helpers shared by the adapters: a cache of the smooth form for solvers that
// ask for the objective and the constraints in separate callbacks, a quadratic
// penalty for gradient solvers without constraints, an archive of distinct
// good points for multi-start refinement, and a sampled start point.
#pragma once

#include <cstdint>
#include <vector>

#include "armplan/optimizers/optimizer.hpp"

namespace armplan {

// Evaluates the smooth form once per point: values() uses double arithmetic,
// derivatives() the values and the exact derivatives in one call. Keeps the
// incumbent of a penalty method: of the points it evaluated that satisfy the
// constraints to `feasibility_tol`, the one with the lowest objective F (a
// solver's own choice of answer, made from the values it asked for).
class SmoothCache {
 public:
  explicit SmoothCache(const Problem& p, double feasibility_tol = 1e-6);
  void values(const double* x);
  void derivatives(const double* x);
  double objective = 0;
  std::vector<double> gradient, constraints, jacobian;  // jacobian: m x n row major
  double max_violation() const;  // max(0, max_i c_i)
  // The incumbent; empty when no evaluated point was feasible.
  const std::vector<double>& incumbent() const { return best_x_; }

 private:
  bool same(const double* x, const std::vector<double>& last) const;
  void consider(const double* x);
  const Problem& p_;
  double tol_;
  std::vector<double> x_values_, x_derivs_;
  std::vector<double> best_x_;
  double best_f_ = 0;
};

// P(x) = F(x) + mu sum_i max(0, c_i(x))^2 and its gradient (may be null).
double quadratic_penalty(SmoothCache& cache, const double* x, double mu, double* gradient);

// The Hessian of the Lagrangian L = w F + sum_r lambda_r c_r at x (n x n, row
// major, symmetrized) by central differences of its exact gradient
// w grad F + J^T lambda: 2n derivative calls of the problem, counted and
// logged like any other; step h_i = 1e-5 max(1, |x_i|), moved inside the
// bounds when x_i is at one (a one-sided difference then).
std::vector<double> lagrangian_hessian(const Problem& p, const double* x, double w,
                                       const double* lambda);

// Up to `capacity` good points that differ pairwise by more than `radius` in
// the bound-normalised infinity norm; a point near a better one is dropped, a
// point better than its near neighbours replaces them.
class Archive {
 public:
  Archive(const Problem& p, int capacity = 32, double radius = 0.1);
  void insert(const std::vector<double>& x, double f);
  std::vector<std::vector<double>> best_first() const;

 private:
  double distance(const std::vector<double>& a, const std::vector<double>& b) const;
  std::vector<double> lo_, span_;
  int capacity_;
  double radius_;
  std::vector<std::pair<double, std::vector<double>>> items_;
};

// Start point for a local method run on its own (no x0): the best by paper
// fitness of `samples` uniform points in the bounds (counted evaluations).
std::vector<double> sampled_start(const Problem& p, std::uint64_t seed, int samples = 100);

}  // namespace armplan
