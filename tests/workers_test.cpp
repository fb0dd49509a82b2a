// src/util/workers.hpp: parallel_for runs every index once on any number of
// threads (oracle: the index set and a closed-form sum), keeps the first
// exception and still runs the rest, serves two callers at once with a pool
// each, and gives Problem::fitness_batch the same values for any thread count
// as one-at-a-time fitness calls.
#include "util/workers.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "armplan/trajectory/trajectory_problem.hpp"

using namespace armplan;

TEST(Workers, EveryIndexOnceForAnyThreadCountAndChunk) {
  for (const int threads : {1, 2, 3, 8, 2, 1, 5})
    for (const long chunk : {1L, 4L, 7L})
      for (const long count : {0L, 1L, 5L, 200L, 1001L}) {
        std::vector<std::atomic<int>> hits(static_cast<size_t>(count));
        std::atomic<long> sum{0};
        parallel_for(count, threads, chunk, [&](long i) {
          hits[static_cast<size_t>(i)].fetch_add(1);
          sum.fetch_add(i);
        });
        for (long i = 0; i < count; ++i) ASSERT_EQ(hits[static_cast<size_t>(i)].load(), 1) << i;
        EXPECT_EQ(sum.load(), count * (count - 1) / 2);  // 0 + 1 + ... + (count - 1)
      }
}

TEST(Workers, FirstExceptionRethrownTheRestStillRun) {
  std::atomic<int> ran{0};
  EXPECT_THROW(parallel_for(100, 3, 4,
                            [&](long i) {
                              ran.fetch_add(1);
                              if (i % 10 == 3) throw std::runtime_error("bad " + std::to_string(i));
                            }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 100);
  // The pool is usable after an exception.
  std::atomic<long> sum{0};
  parallel_for(50, 3, 4, [&](long i) { sum.fetch_add(i); });
  EXPECT_EQ(sum.load(), 50 * 49 / 2);
}

TEST(Workers, TwoCallersAtOnce) {
  std::vector<long> sums(2, 0);
  std::vector<std::thread> callers;
  for (int c = 0; c < 2; ++c)
    callers.emplace_back([&, c] {
      for (int round = 0; round < 50; ++round) {
        std::atomic<long> s{0};
        parallel_for(300, 2, 4, [&](long i) { s.fetch_add(i + c); });
        sums[static_cast<size_t>(c)] += s.load();
      }
    });
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(sums[0], 50L * (300 * 299 / 2));
  EXPECT_EQ(sums[1], 50L * (300 * 299 / 2 + 300));
}

TEST(Workers, FitnessBatchEqualsSingleCallsForAnyThreadCount) {
  const TrajectoryProblem p(*builtin_scenario("paper-obstacle"));
  std::mt19937_64 rng(7);
  std::vector<std::vector<double>> xs(97, std::vector<double>(p.dimension()));
  for (auto& x : xs)
    for (int i = 0; i < p.dimension(); ++i)
      x[i] = std::uniform_real_distribution<double>(p.lower()[i], p.upper()[i])(rng);
  std::vector<double> single;
  for (const auto& x : xs) single.push_back(p.fitness(x.data()));
  for (const int threads : {1, 2, 4}) {
    const std::vector<double> batch = p.fitness_batch(xs, threads);
    ASSERT_EQ(batch.size(), single.size());
    for (size_t i = 0; i < xs.size(); ++i)
      EXPECT_EQ(batch[i], single[i]) << "point " << i << ", " << threads << " threads";  // same bits
  }
}
