#include "armplan/bench/stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "util/rng.hpp"

namespace armplan::bench {

Interval95 bootstrap(int n, const std::function<double(const std::vector<int>&)>& statistic,
                     int resamples, std::uint64_t seed) {
  if (n <= 0) return {NAN, NAN};
  Rng rng(seed);
  std::vector<double> values;
  values.reserve(resamples);
  std::vector<int> idx(n);
  for (int b = 0; b < resamples; ++b) {
    for (int& i : idx) i = static_cast<int>(rng.below(static_cast<std::uint64_t>(n)));
    values.push_back(statistic(idx));
  }
  std::sort(values.begin(), values.end());
  // Percentiles by the nearest-rank rule (an +inf statistic stays +inf).
  auto at = [&](double q) {
    const size_t k = static_cast<size_t>(std::ceil(q * values.size()));
    return values[std::clamp<size_t>(k, 1, values.size()) - 1];
  };
  return {at(0.025), at(0.975)};
}

namespace {

// U of a: sum over pairs of [a < b] + 1/2 [a == b].
double u_of(const std::vector<double>& a, const std::vector<double>& b) {
  double u = 0;
  for (double x : a)
    for (double y : b) u += x < y ? 1.0 : (x == y ? 0.5 : 0.0);
  return u;
}

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

}  // namespace

RankSum rank_sum(const std::vector<double>& a, const std::vector<double>& b) {
  RankSum r;
  const int n = static_cast<int>(a.size()), m = static_cast<int>(b.size());
  if (n == 0 || m == 0) return r;
  r.u = u_of(a, b);
  std::vector<double> all(a);
  all.insert(all.end(), b.begin(), b.end());
  std::vector<double> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  const bool ties = std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
  const double mean = 0.5 * n * m;
  const double dev = std::abs(r.u - mean);
  if (!ties && n * m <= 2500) {
    // Arrangements of i values of a and j of b with U = u: the largest value
    // is in a (it precedes no b: c(i-1, j, u)) or in b (every a precedes it:
    // c(i, j-1, u - i)).
    const int max_u = n * m;
    std::vector<std::vector<double>> prev(m + 1), cur(m + 1);
    // c(0, j, u) = [u == 0]
    for (int j = 0; j <= m; ++j) {
      prev[j].assign(max_u + 1, 0.0);
      prev[j][0] = 1;
    }
    for (int i = 1; i <= n; ++i) {
      for (int j = 0; j <= m; ++j) {
        cur[j].assign(max_u + 1, 0.0);
        for (int u = 0; u <= i * j; ++u) {
          double c = prev[j][u];                                 // largest in a
          if (j > 0 && u - i >= 0) c += cur[j - 1][u - i];       // largest in b
          cur[j][u] = c;
        }
      }
      std::swap(prev, cur);
    }
    const std::vector<double>& count = prev[m];
    const double total = std::accumulate(count.begin(), count.end(), 0.0);
    double tail = 0;
    for (int u = 0; u <= max_u; ++u)
      if (std::abs(u - mean) >= dev - 1e-9) tail += count[u];
    r.p = std::min(1.0, tail / total);
    r.exact = true;
    return r;
  }
  // With ties: enumerate the splits of the pooled values when there are few.
  double splits = 1;
  for (int k = 1; k <= n; ++k) splits = splits * (m + k) / k;
  if (splits <= 200000) {
    const int N = n + m;
    std::vector<int> pick(n);
    std::iota(pick.begin(), pick.end(), 0);
    double hits = 0, count = 0;
    std::vector<double> x(n), y;
    while (true) {
      y.clear();
      for (int i = 0, k = 0; i < N; ++i) {
        if (k < n && pick[k] == i) x[k++] = all[i];
        else y.push_back(all[i]);
      }
      count += 1;
      if (std::abs(u_of(x, y) - mean) >= dev - 1e-9) hits += 1;
      int k = n - 1;
      while (k >= 0 && pick[k] == N - n + k) --k;
      if (k < 0) break;
      ++pick[k];
      for (int j = k + 1; j < n; ++j) pick[j] = pick[j - 1] + 1;
    }
    r.p = std::min(1.0, hits / count);
    r.exact = true;
    return r;
  }
  // Normal approximation: variance with the tie correction, continuity 1/2.
  double tie_term = 0;
  for (size_t i = 0; i < sorted.size();) {
    size_t j = i;
    while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
    const double t = static_cast<double>(j - i);
    tie_term += t * t * t - t;
    i = j;
  }
  const double N = n + m;
  const double var = n * m / 12.0 * ((N + 1) - tie_term / (N * (N - 1)));
  if (var <= 0) return r;  // every value equal
  const double z = std::max(0.0, dev - 0.5) / std::sqrt(var);
  r.p = std::min(1.0, 2 * (1 - normal_cdf(z)));
  return r;
}

std::vector<double> holm(const std::vector<double>& p) {
  const size_t m = p.size();
  std::vector<size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p[a] < p[b]; });
  std::vector<double> adj(m);
  double running = 0;
  for (size_t k = 0; k < m; ++k) {
    running = std::max(running, std::min(1.0, (m - k) * p[order[k]]));
    adj[order[k]] = running;
  }
  return adj;
}

}  // namespace armplan::bench
