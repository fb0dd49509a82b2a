// The bench's statistics against values worked by hand and by brute force:
// the exact rank-sum distribution for 3 + 3, a permutation test written
// here for tied samples, Holm on a worked example, bootstrap intervals of
// samples whose resampling distribution is known.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "armplan/bench/stats.hpp"

using namespace armplan::bench;

TEST(RankSum, ExactForSmallSamplesWithoutTies) {
  // n = m = 3: U takes 0..9 with counts 1 1 2 3 3 3 3 2 1 1 (20 arrangements).
  RankSum r = rank_sum({1, 2, 3}, {4, 5, 6});
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.u, 9);
  EXPECT_DOUBLE_EQ(r.p, 2.0 / 20);  // U = 0 or 9
  r = rank_sum({1, 3, 5}, {2, 4, 6});
  EXPECT_EQ(r.u, 6);
  EXPECT_DOUBLE_EQ(r.p, 14.0 / 20);  // |U - 4.5| >= 1.5: U in 0..3 or 6..9
  r = rank_sum({4, 5, 6}, {1, 2, 3});
  EXPECT_EQ(r.u, 0);
  EXPECT_DOUBLE_EQ(r.p, 0.1);
  // 5 + 5, completely separated: 2 of C(10, 5) = 252 arrangements.
  r = rank_sum({1, 2, 3, 4, 5}, {6, 7, 8, 9, 10});
  EXPECT_DOUBLE_EQ(r.p, 2.0 / 252);
}

// A permutation test written independently: all C(n+m, n) splits of the
// pooled values, U by midranks.
double brute_p(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> all(a);
  all.insert(all.end(), b.begin(), b.end());
  const int n = a.size(), N = all.size();
  auto midrank_u = [&](unsigned mask) {
    // rank sum of the chosen values with midranks, minus n(n+1)/2
    double rs = 0;
    for (int i = 0; i < N; ++i) {
      if (!(mask >> i & 1)) continue;
      double less = 0, equal = 0;
      for (int j = 0; j < N; ++j) {
        less += all[j] < all[i];
        equal += all[j] == all[i];
      }
      rs += less + (equal + 1) / 2;
    }
    return rs - n * (n + 1) / 2.0;
  };
  // U of a counts pairs with a > b here; the two-sided test is symmetric.
  const double mean = n * (N - n) / 2.0;
  const double observed = std::abs(midrank_u((1u << n) - 1) - mean);
  double hits = 0, total = 0;
  for (unsigned mask = 0; mask < (1u << N); ++mask) {
    if (__builtin_popcount(mask) != n) continue;
    ++total;
    hits += std::abs(midrank_u(mask) - mean) >= observed - 1e-9;
  }
  return hits / total;
}

TEST(RankSum, ExactWithTiesAndInfeasibleRunsLast) {
  const double inf = INFINITY;
  const std::vector<double> a = {12.0, 12.0, 12.5, inf, 11.9}, b = {12.0, 13.0, inf, inf, 14.0, 12.5};
  const RankSum r = rank_sum(a, b);
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.p, brute_p(a, b), 1e-12);
  // U by hand: pairs a < b plus half the ties.
  double u = 0;
  for (double x : a)
    for (double y : b) u += x < y ? 1 : (x == y ? 0.5 : 0);
  EXPECT_EQ(r.u, u);
  EXPECT_EQ(rank_sum({1, 1, 1}, {1, 1, 1}).p, 1.0);
}

TEST(RankSum, NormalApproximationForLargeTiedSamples) {
  // 40 + 40 with ties: normal with tie correction. Identical samples: p = 1;
  // a clear shift: z = (|U - nm/2| - 1/2) / sd, computed here from the
  // textbook formula with midrank ties (values 0..9, four copies each side).
  std::vector<double> a, b;
  for (int k = 0; k < 40; ++k) {
    a.push_back(k % 10);
    b.push_back(k % 10 + 3);
  }
  const RankSum r = rank_sum(a, b);
  EXPECT_FALSE(r.exact);
  double u = 0;
  for (double x : a)
    for (double y : b) u += x < y ? 1 : (x == y ? 0.5 : 0);
  // ties: values 0..12; counts 4 (0,1,2), 8 (3..9), 4 (10,11,12)
  const double N = 80, tie = 6 * (64 - 4) + 7 * (512 - 8);
  const double sd = std::sqrt(40.0 * 40 / 12 * ((N + 1) - tie / (N * (N - 1))));
  const double z = (std::abs(u - 800) - 0.5) / sd;
  EXPECT_NEAR(r.p, std::erfc(z / std::sqrt(2.0)), 1e-12);
  EXPECT_LT(r.p, 1e-3);
  EXPECT_EQ(rank_sum(a, a).p, 1.0);
}

TEST(Holm, WorkedExample) {
  // p = 0.01, 0.04, 0.03, 0.005 (m = 4); sorted 0.005, 0.01, 0.03, 0.04 ->
  // 4(0.005) = 0.02, 3(0.01) = 0.03, max(0.03, 2(0.03)) = 0.06, max(0.06, 0.04) = 0.06.
  const std::vector<double> adj = holm({0.01, 0.04, 0.03, 0.005});
  ASSERT_EQ(adj.size(), 4u);
  EXPECT_DOUBLE_EQ(adj[0], 0.03);
  EXPECT_DOUBLE_EQ(adj[1], 0.06);
  EXPECT_DOUBLE_EQ(adj[2], 0.06);
  EXPECT_DOUBLE_EQ(adj[3], 0.02);
  EXPECT_DOUBLE_EQ(holm({0.6, 0.9})[0], 1.0);  // capped at 1
}

TEST(Bootstrap, KnownResamplingDistributions) {
  const std::vector<double> constant(7, 3.5);
  auto mean_of = [](const std::vector<double>& v) {
    return [&v](const std::vector<int>& idx) {
      double s = 0;
      for (int i : idx) s += v[i];
      return s / idx.size();
    };
  };
  Interval95 ci = bootstrap(7, mean_of(constant), 1000, 3);
  EXPECT_EQ(ci.lower, 3.5);
  EXPECT_EQ(ci.upper, 3.5);
  // {0, 1}: the resampled mean is 0, 1/2, 1 with probability 1/4, 1/2, 1/4,
  // so the 2.5% and 97.5% points are 0 and 1.
  const std::vector<double> two = {0, 1};
  ci = bootstrap(2, mean_of(two), 2000, 5);
  EXPECT_EQ(ci.lower, 0.0);
  EXPECT_EQ(ci.upper, 1.0);
  // Seeded: the same seed, the same interval; inside the sample's range.
  std::vector<double> v(15);
  std::iota(v.begin(), v.end(), 1.0);
  const Interval95 a = bootstrap(15, mean_of(v), 1000, 9), b = bootstrap(15, mean_of(v), 1000, 9);
  EXPECT_EQ(a.lower, b.lower);
  EXPECT_EQ(a.upper, b.upper);
  EXPECT_LT(a.lower, 8.0);
  EXPECT_GT(a.upper, 8.0);
  EXPECT_GE(a.lower, 1.0);
  EXPECT_LE(a.upper, 15.0);
}
