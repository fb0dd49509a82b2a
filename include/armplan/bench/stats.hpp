// Statistics for the bench tables (pure functions): bootstrap percentile
// intervals (seeded, as COCO's bootstrapped ERT), the two-sided Wilcoxon
// rank-sum (Mann-Whitney U) test, Holm's step-down correction.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace armplan::bench {

struct Interval95 {
  double lower = 0, upper = 0;
};

// Percentile interval [2.5%, 97.5%] of `statistic` over `resamples`
// resamples with replacement of the indices 0..n-1 (Rng seeded by `seed`;
// the same seed gives the same interval). The statistic may be +inf.
Interval95 bootstrap(int n, const std::function<double(const std::vector<int>&)>& statistic,
                     int resamples = 1000, std::uint64_t seed = 1);

struct RankSum {
  double u = 0;        // U of the first sample: pairs (a, b) with a < b, ties count 1/2
  double p = 1;        // two-sided p-value
  bool exact = false;  // from the permutation distribution (else normal, tie-corrected)
};

// Two-sided Wilcoxon rank-sum test of a against b (lower is better; +inf
// values rank last and tie with each other). Exact for small samples: the
// permutation distribution of U, by counting when there are no ties, by
// enumerating the splits (at most 200,000) when there are; otherwise the
// normal approximation with tie and continuity corrections.
RankSum rank_sum(const std::vector<double>& a, const std::vector<double>& b);

// Holm's step-down adjusted p-values, in the order given.
std::vector<double> holm(const std::vector<double>& p);

}  // namespace armplan::bench
