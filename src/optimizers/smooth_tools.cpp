#include "optimizers/smooth_tools.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "util/rng.hpp"

namespace armplan {

SmoothCache::SmoothCache(const Problem& p, double feasibility_tol)
    : gradient(p.dimension()),
      constraints(p.num_constraints()),
      jacobian(static_cast<size_t>(p.num_constraints()) * p.dimension()),
      p_(p),
      tol_(feasibility_tol) {}

void SmoothCache::consider(const double* x) {
  if (!(max_violation() <= tol_) || !std::isfinite(objective)) return;
  if (best_x_.empty() || objective < best_f_) {
    best_x_.assign(x, x + p_.dimension());
    best_f_ = objective;
  }
}

bool SmoothCache::same(const double* x, const std::vector<double>& last) const {
  return !last.empty() && std::memcmp(x, last.data(), last.size() * sizeof(double)) == 0;
}

void SmoothCache::values(const double* x) {
  if (same(x, x_values_) || same(x, x_derivs_)) return;
  p_.smooth(x, &objective, nullptr, constraints.data(), nullptr);
  x_values_.assign(x, x + p_.dimension());
  consider(x);
}

void SmoothCache::derivatives(const double* x) {
  if (same(x, x_derivs_)) return;
  p_.smooth(x, &objective, gradient.data(), constraints.data(), jacobian.data());
  x_derivs_.assign(x, x + p_.dimension());
  x_values_ = x_derivs_;
  consider(x);
}

double SmoothCache::max_violation() const {
  double v = 0;
  for (double c : constraints) v = std::max(v, c);
  return v;
}

double quadratic_penalty(SmoothCache& cache, const double* x, double mu, double* gradient) {
  if (gradient)
    cache.derivatives(x);
  else
    cache.values(x);
  const size_t n = cache.gradient.size(), m = cache.constraints.size();
  double value = cache.objective;
  if (gradient) std::copy(cache.gradient.begin(), cache.gradient.end(), gradient);
  for (size_t r = 0; r < m; ++r) {
    const double c = cache.constraints[r];
    if (c <= 0) continue;
    value += mu * c * c;
    if (gradient)
      for (size_t i = 0; i < n; ++i) gradient[i] += 2 * mu * c * cache.jacobian[r * n + i];
  }
  return value;
}

std::vector<double> lagrangian_hessian(const Problem& p, const double* x, double w,
                                       const double* lambda) {
  const int n = p.dimension(), m = p.num_constraints();
  std::vector<double> xs(x, x + n), g(n), c(m), J(static_cast<size_t>(n) * m), gp(n), gm(n);
  std::vector<double> H(static_cast<size_t>(n) * n);
  auto gradient_at = [&](std::vector<double>& out) {
    double f;
    p.smooth(xs.data(), &f, g.data(), c.data(), J.data());
    for (int i = 0; i < n; ++i) {
      double v = w * g[i];
      for (int r = 0; r < m; ++r) v += lambda[r] * J[static_cast<size_t>(r) * n + i];
      out[i] = v;
    }
  };
  for (int i = 0; i < n; ++i) {
    const double h = 1e-5 * std::max(1.0, std::abs(x[i]));
    const double hi = std::min(x[i] + h, p.upper()[i]), lo = std::max(x[i] - h, p.lower()[i]);
    if (!(hi > lo)) continue;  // a gene fixed by its bounds: no curvature along it
    xs[i] = hi;
    gradient_at(gp);
    xs[i] = lo;
    gradient_at(gm);
    xs[i] = x[i];
    for (int j = 0; j < n; ++j) H[static_cast<size_t>(i) * n + j] = (gp[j] - gm[j]) / (hi - lo);
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < i; ++j) {
      const double v = 0.5 * (H[static_cast<size_t>(i) * n + j] + H[static_cast<size_t>(j) * n + i]);
      H[static_cast<size_t>(i) * n + j] = H[static_cast<size_t>(j) * n + i] = v;
    }
  return H;
}

Archive::Archive(const Problem& p, int capacity, double radius)
    : lo_(p.lower()), capacity_(capacity), radius_(radius) {
  for (int i = 0; i < p.dimension(); ++i)
    span_.push_back(std::max(1e-300, p.upper()[i] - p.lower()[i]));
}

double Archive::distance(const std::vector<double>& a, const std::vector<double>& b) const {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]) / span_[i]);
  return d;
}

void Archive::insert(const std::vector<double>& x, double f) {
  if (!std::isfinite(f)) return;
  for (const auto& [fi, xi] : items_)
    if (distance(x, xi) <= radius_ && fi <= f) return;  // a better neighbour exists
  std::erase_if(items_, [&](const auto& it) { return distance(x, it.second) <= radius_; });
  items_.emplace_back(f, x);
  if (static_cast<int>(items_.size()) > capacity_) {
    auto worst = std::max_element(items_.begin(), items_.end(),
                                  [](const auto& a, const auto& b) { return a.first < b.first; });
    items_.erase(worst);
  }
}

std::vector<std::vector<double>> Archive::best_first() const {
  auto sorted = items_;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::vector<double>> out;
  for (auto& it : sorted) out.push_back(std::move(it.second));
  return out;
}

std::vector<double> sampled_start(const Problem& p, std::uint64_t seed, int samples) {
  Rng rng(seed ^ 0x5eed5eedULL);
  std::vector<double> best, x(p.dimension());
  double fbest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < samples; ++k) {
    for (int i = 0; i < p.dimension(); ++i) x[i] = rng.uniform(p.lower()[i], p.upper()[i]);
    const double f = p.fitness(x.data());
    if (best.empty() || f < fbest) {
      best = x;
      fbest = f;
    }
  }
  return best;
}

}  // namespace armplan
