#include "core/pinned_genes.hpp"

#include <algorithm>
#include <stdexcept>

namespace armplan {

PinnedGenes::PinnedGenes(const Problem& base, std::vector<Collapsible::Pin> pins) : base_(base) {
  const int n = base.dimension();
  std::vector<char> is_pinned(n, 0);
  pinned_.assign(n, 0.0);
  for (const Collapsible::Pin& p : pins) {
    if (p.gene < 0 || p.gene >= n)
      throw std::invalid_argument("PinnedGenes: gene " + std::to_string(p.gene) + " of " +
                                  std::to_string(n));
    if (is_pinned[p.gene])
      throw std::invalid_argument("PinnedGenes: gene " + std::to_string(p.gene) + " pinned twice");
    if (!(p.value >= base.lower()[p.gene] && p.value <= base.upper()[p.gene]))
      throw std::invalid_argument("PinnedGenes: gene " + std::to_string(p.gene) + " value " +
                                  std::to_string(p.value) + " outside its bounds");
    is_pinned[p.gene] = 1;
    pinned_[p.gene] = p.value;
  }
  for (int i = 0; i < n; ++i)
    if (!is_pinned[i]) {
      free_.push_back(i);
      lower_.push_back(base.lower()[i]);
      upper_.push_back(base.upper()[i]);
    }
  charge_to(base);
}

std::string PinnedGenes::name() const { return base_.name() + " (genes pinned)"; }
std::string PinnedGenes::gene_name(int i) const { return base_.gene_name(free_.at(i)); }

std::vector<double> PinnedGenes::full(const double* z) const {
  std::vector<double> x = pinned_;
  for (size_t k = 0; k < free_.size(); ++k) x[free_[k]] = z[k];
  return x;
}

void PinnedGenes::lift(const double* z, double* x) const {
  std::copy(pinned_.begin(), pinned_.end(), x);
  for (size_t k = 0; k < free_.size(); ++k) x[free_[k]] = z[k];
}

bool PinnedGenes::acceptable(const double* z) const { return base_.acceptable(full(z).data()); }
double PinnedGenes::evaluate_fitness(const double* z) const {
  return base_.evaluate_fitness(full(z).data());
}
Score PinnedGenes::evaluate_score(const double* z) const {
  return base_.evaluate_score(full(z).data());
}
double PinnedGenes::evaluate_penalized(const double* z, Score* score) const {
  return base_.evaluate_penalized(full(z).data(), score);
}
int PinnedGenes::simd_lanes() const { return base_.simd_lanes(); }

void PinnedGenes::evaluate_scores(const double* const* zs, int count, Score* out) const {
  std::vector<std::vector<double>> xs;
  std::vector<const double*> ptrs;
  xs.reserve(count);
  for (int k = 0; k < count; ++k) ptrs.push_back(xs.emplace_back(full(zs[k])).data());
  base_.evaluate_scores(ptrs.data(), count, out);
}

void PinnedGenes::evaluate_smooth(const double* z, double* objective, double* gradient,
                                  double* constraints, double* jacobian) const {
  const std::vector<double> x = full(z);
  const int n = base_.dimension(), d = dimension(), m = base_.num_constraints();
  std::vector<double> g(gradient ? n : 0), J(jacobian ? static_cast<size_t>(m) * n : 0);
  base_.evaluate_smooth(x.data(), objective, gradient ? g.data() : nullptr, constraints,
                        jacobian ? J.data() : nullptr);
  for (int k = 0; k < d; ++k) {
    if (gradient) gradient[k] = g[free_[k]];
    if (jacobian)
      for (int r = 0; r < m; ++r)
        jacobian[static_cast<size_t>(r) * d + k] = J[static_cast<size_t>(r) * n + free_[k]];
  }
}

}  // namespace armplan
