// A view of a problem with some genes pinned to fixed values: the other
// genes, in their order, are its decision vector, with their bounds. Its
// fitness, penalized fitness, smooth form (the free genes' columns of the
// gradient and Jacobian), acceptable() and gene names are the problem's at
// the full point; every call is counted and logged as the problem's too
// (Problem::charge_to), once. For a global search of a subspace the problem
// suggests (Collapsible::collapsed_start), whose answer full() maps back.
#pragma once

#include <string>
#include <vector>

#include "armplan/core/capabilities.hpp"
#include "armplan/core/problem.hpp"

namespace armplan {

class PinnedGenes final : public Problem {
 public:
  // Throws std::invalid_argument if a pin's gene is not one of base's, is
  // pinned twice, or its value is outside that gene's bounds.
  PinnedGenes(const Problem& base, std::vector<Collapsible::Pin> pins);

  std::string name() const override;
  int dimension() const override { return static_cast<int>(free_.size()); }
  const std::vector<double>& lower() const override { return lower_; }
  const std::vector<double>& upper() const override { return upper_; }
  int num_constraints() const override { return base_.num_constraints(); }
  std::string gene_name(int i) const override;
  bool acceptable(const double* z) const override;

  // The base problem's point: the pins' values and z's free genes.
  std::vector<double> full(const double* z) const;
  std::vector<double> full(const std::vector<double>& z) const { return full(z.data()); }

 protected:
  double evaluate_fitness(const double* z) const override;
  Score evaluate_score(const double* z) const override;
  double evaluate_penalized(const double* z, Score* score) const override;
  int simd_lanes() const override;
  void evaluate_scores(const double* const* zs, int count, Score* out) const override;
  void evaluate_smooth(const double* z, double* objective, double* gradient, double* constraints,
                       double* jacobian) const override;
  void lift(const double* z, double* x) const override;

 private:
  const Problem& base_;
  std::vector<double> pinned_;  // the base's point with every free gene 0
  std::vector<int> free_;       // the free genes' indices in base, ascending
  std::vector<double> lower_, upper_;
};

}  // namespace armplan
