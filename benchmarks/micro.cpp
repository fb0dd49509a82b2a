// Micro-benchmarks of the inner loops (Google Benchmark). Figures and ratios:
// benchmarks/README.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "armplan/solvers/solvers.hpp"
#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/ga/ga.hpp"
#include "armplan/optimizers/chain.hpp"
#include "armplan/core/evaluation_log.hpp"
#include "armplan/model/robot.hpp"
#include "util/rng.hpp"
#include "trajectory/simd_fitness.hpp"
#include "armplan/suite/suite.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

using namespace armplan;

namespace {

// ga>ipopt's best on paper-obstacle (seed 1), rounded to 4 decimals.
const std::vector<double> kX = {0.2765, 1.7234, 0.3848, -2.4133, -0.5448,
                                0.5390, 0.5849, 3.5543, 1.9621};

const TrajectoryProblem& problem() {
  static const TrajectoryProblem p(*builtin_scenario("paper-obstacle"));
  return p;
}

// The dense verification of an answer (what the success rule pays per
// improvement it checks): ga>ipopt's point above (Arg 0) and the hybrid's
// paper-obstacle answer of seed 1 (Arg 1), which touches the obstacle.
void BM_Verify(benchmark::State& st) {
  static const std::vector<double> kTouching = {0.643239, 2.018232, -0.662510, -3.096644, 0.415319,
                                                0.785398, 0.000640, 0.970162, 1.366137};
  const auto& p = problem();
  const std::vector<double>& x = st.range(0) == 0 ? kX : kTouching;
  for (auto _ : st) benchmark::DoNotOptimize(p.verify(x.data()));
}
BENCHMARK(BM_Verify)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_PaperFitness(benchmark::State& st) {
  const auto& p = problem();
  for (auto _ : st) benchmark::DoNotOptimize(p.fitness(kX.data()));
}
BENCHMARK(BM_PaperFitness);

// The same call observed by an evaluation log (as in every solver run): the
// log's cost per call is the difference. A fresh log every 16,200 calls, the
// size of the paper's run, so that it does not grow without bound. Argument
// 1: the log's clocks started (each call stamped, a CPU knot every 2 ms), as
// Optimizer::minimize does; 0: without them.
void BM_PaperFitnessLogged(benchmark::State& st) {
  const auto& p = problem();
  const bool timed = st.range(0) != 0;
  auto fresh = [&](std::unique_ptr<EvaluationLog>& log, std::unique_ptr<LogScope>& scope) {
    scope.reset();
    log = std::make_unique<EvaluationLog>(16200);
    scope = std::make_unique<LogScope>(p, *log);
    if (timed) log->start(CLOCK_THREAD_CPUTIME_ID);
  };
  std::unique_ptr<EvaluationLog> log;
  std::unique_ptr<LogScope> scope;
  fresh(log, scope);
  long calls = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(p.fitness(kX.data()));
    if (++calls % 16200 == 0) {
      st.PauseTiming();
      fresh(log, scope);
      st.ResumeTiming();
    }
  }
}
BENCHMARK(BM_PaperFitnessLogged)->Arg(0)->Arg(1);

// A GA generation's worth of points (200 near kX: every gene moved by up to
// 1% of its range, all reachable), one thread, by Problem::fitness_batch:
// argument 0 the exact kernel (point by point), 1 the SIMD one (the widest
// this CPU runs). items_per_second: evaluations per second.
std::vector<std::vector<double>> near_kx(int count) {
  const auto& p = problem();
  std::vector<std::vector<double>> xs;
  std::uint64_t z = 12345;
  for (int k = 0; k < count; ++k) {
    std::vector<double> x = kX;
    for (int i = 0; i < p.dimension(); ++i) {
      z = z * 6364136223846793005ULL + 1442695040888963407ULL;
      const double u = static_cast<double>(z >> 11) * 0x1.0p-53 - 0.5;
      x[i] = std::min(p.upper()[i], std::max(p.lower()[i], x[i] + 0.02 * u * (p.upper()[i] - p.lower()[i])));
    }
    xs.push_back(x);
  }
  return xs;
}

void BM_FitnessBatch(benchmark::State& st) {
  const auto& p = problem();
  const auto xs = near_kx(200);
  const auto kernel = st.range(0) ? Problem::BatchKernel::simd : Problem::BatchKernel::exact;
  for (auto _ : st) benchmark::DoNotOptimize(p.fitness_batch(xs, 1, kernel));
  st.SetItemsProcessed(st.iterations() * static_cast<long>(xs.size()));
  st.SetLabel(st.range(0) ? simd::to_string(simd::best_arch()) : "exact");
}
BENCHMARK(BM_FitnessBatch)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One kernel by name on the same points: 1 AVX2 (4 lanes), 2 AVX-512 (8).
void BM_SimdKernel(benchmark::State& st) {
  const auto& p = problem();
  const simd::Arch arch = st.range(0) == 2 ? simd::Arch::avx512 : simd::Arch::avx2;
  if (arch == simd::Arch::avx512 && simd::best_arch() != simd::Arch::avx512) {
    st.SkipWithError("no AVX-512 on this CPU");
    return;
  }
  const auto xs = near_kx(200);
  const int lanes = simd::lanes(arch);
  std::vector<Score> out(xs.size());
  for (auto _ : st) {
    for (size_t k = 0; k < xs.size(); k += lanes) {
      const double* ptrs[8];
      const int m = static_cast<int>(std::min<size_t>(lanes, xs.size() - k));
      for (int l = 0; l < m; ++l) ptrs[l] = xs[k + l].data();
      simd::scores(p, arch, ptrs, m, out.data() + k);
    }
    benchmark::DoNotOptimize(out.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<long>(xs.size()));
  st.SetLabel(simd::to_string(arch));
}
BENCHMARK(BM_SimdKernel)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_SmoothValues(benchmark::State& st) {
  const auto& p = problem();
  std::vector<double> c(p.num_constraints());
  double f;
  for (auto _ : st) {
    p.smooth(kX.data(), &f, nullptr, c.data(), nullptr);
    benchmark::DoNotOptimize(c.data());
  }
}
BENCHMARK(BM_SmoothValues);

// Objective, gradient, constraints and Jacobian as the solvers get them:
// values by the value code, derivatives by the analytic kernel
// (smooth_tangents.hpp) of the widest instruction set the CPU has
// (ARMPLAN_SIMD=none|avx2 caps it).
void BM_SmoothAutodiff(benchmark::State& st) {
  const auto& p = problem();
  const int n = p.dimension(), m = p.num_constraints();
  std::vector<double> g(n), c(m), J(n * m);
  double f;
  for (auto _ : st) {
    p.smooth(kX.data(), &f, g.data(), c.data(), J.data());
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_SmoothAutodiff);

// The same with the derivative kernel of one instruction set (the argument:
// 0 baseline x86-64, 1 AVX2, 2 AVX-512), to compare them in one run.
void BM_SmoothKernel(benchmark::State& st) {
  const simd::Arch arch = st.range(0) == 2   ? simd::Arch::avx512
                          : st.range(0) == 1 ? simd::Arch::avx2
                                             : simd::Arch::none;
  if ((arch == simd::Arch::avx512 && simd::best_arch() != simd::Arch::avx512) ||
      (arch == simd::Arch::avx2 && simd::best_arch() == simd::Arch::none)) {
    st.SkipWithError("this CPU lacks the instruction set");
    return;
  }
  const auto& p = problem();
  const int n = p.dimension(), m = p.num_constraints();
  std::vector<double> g(n), c(m), J(n * m);
  double f;
  for (auto _ : st) {
    p.smooth_derivatives(arch, kX.data(), &f, g.data(), c.data(), J.data());
    benchmark::DoNotOptimize(J.data());
  }
  st.SetLabel(simd::to_string(arch));
}
BENCHMARK(BM_SmoothKernel)->Arg(0)->Arg(1)->Arg(2);

// A derivative call's cost in fitness calls (the bench's fitness-equivalent
// weight, src/runner/runner.cpp's measure_cost) by the problem's size and the
// kernel's pass width. First argument: the instance, 0 paper-obstacle (9
// genes), 1 arms/n4/1 (12), 2 arms/n5/1 (15), 3 via/m2-free/1 (16),
// 4 via/m3-free/1 (23), 5 via/m3-obstacle/1 (23); second: the width (9, 16,
// 24; 0 what the solvers get: the narrowest that holds every gene). Each
// iteration times the fitness and then the derivatives (objective,
// gradient, constraints, Jacobian) at the same 20 random reachable points;
// the counter is the ratio of the two sums.
void BM_DerivativeWeight(benchmark::State& st) {
  static const char* const kInstances[] = {"paper-obstacle", "arms/n4/1", "arms/n5/1",
                                           "via/m2-free/1", "via/m3-free/1", "via/m3-obstacle/1"};
  const std::string id = kInstances[st.range(0)];
  const TrajectoryProblem p(is_suite_instance(id) ? suite_instance(id) : *builtin_scenario(id));
  const int width = static_cast<int>(st.range(1));
  Rng rng(7);
  std::vector<std::vector<double>> xs;
  while (xs.size() < 20) {
    std::vector<double> x(p.dimension());
    for (int i = 0; i < p.dimension(); ++i) x[i] = rng.uniform(p.lower()[i], p.upper()[i]);
    if (p.plan(x.data()).reachable) xs.push_back(std::move(x));
  }
  const int n = p.dimension(), m = p.num_constraints();
  std::vector<double> g(n), c(m), J(static_cast<size_t>(n) * m);
  double f = 0, fitness_s = 0, derivatives_s = 0;
  using Clock = std::chrono::steady_clock;
  for (auto _ : st) {
    const auto t0 = Clock::now();
    for (const auto& x : xs) f += p.fitness(x.data());
    const auto t1 = Clock::now();
    for (const auto& x : xs)
      p.smooth_derivatives(simd::best_arch(), x.data(), &f, g.data(), c.data(), J.data(), width);
    const auto t2 = Clock::now();
    benchmark::DoNotOptimize(J.data());
    fitness_s += std::chrono::duration<double>(t1 - t0).count();
    derivatives_s += std::chrono::duration<double>(t2 - t1).count();
  }
  benchmark::DoNotOptimize(f);
  st.counters["genes"] = n;
  st.counters["fitness_equivalents"] = derivatives_s / fitness_s;
  st.SetLabel(id + " width " + (width ? std::to_string(width) : "auto"));
}
BENCHMARK(BM_DerivativeWeight)
    ->Args({0, 9})
    ->Args({0, 16})
    ->Args({1, 9})
    ->Args({1, 0})
    ->Args({2, 9})
    ->Args({2, 0})
    ->Args({3, 9})
    ->Args({3, 0})
    ->Args({4, 9})
    ->Args({4, 16})
    ->Args({4, 0})
    ->Args({5, 9})
    ->Args({5, 0})
    ->Unit(benchmark::kMicrosecond);

// The same by forward-mode autodiff through the value code (Ceres' Jets):
// what evaluate_smooth computed before the analytic kernel, kept as its
// reference (TrajectoryProblem::smooth_autodiff). Uncounted.
void BM_SmoothJets(benchmark::State& st) {
  const auto& p = problem();
  const int n = p.dimension(), m = p.num_constraints();
  std::vector<double> g(n), c(m), J(n * m);
  double f;
  for (auto _ : st) {
    p.smooth_autodiff(kX.data(), &f, g.data(), c.data(), J.data());
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_SmoothJets);

// The same by central finite differences (2n + 1 value evaluations).
void BM_SmoothFiniteDifferences(benchmark::State& st) {
  const auto& p = problem();
  const int n = p.dimension(), m = p.num_constraints();
  std::vector<double> g(n), c(m), J(n * m), cp(m), cm(m), x = kX;
  double f, fp, fm;
  for (auto _ : st) {
    p.smooth(x.data(), &f, nullptr, c.data(), nullptr);
    for (int i = 0; i < n; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
      x[i] = kX[i] + h;
      p.smooth(x.data(), &fp, nullptr, cp.data(), nullptr);
      x[i] = kX[i] - h;
      p.smooth(x.data(), &fm, nullptr, cm.data(), nullptr);
      x[i] = kX[i];
      g[i] = (fp - fm) / (2 * h);
      for (int r = 0; r < m; ++r) J[r * n + i] = (cp[r] - cm[r]) / (2 * h);
    }
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_SmoothFiniteDifferences);

// GA generations of 200 offspring on 1 or 2 threads (the argument): a run of
// 10 generations (plus its initial population of 200), items = generations.
// Real time and the process' CPU time (all threads): with idle workers that
// sleep, 2 threads should cost about the CPU of 1.
void BM_GaGenerations(benchmark::State& st) {
  const auto& p = problem();
  RunOptions o;
  o.budget = 200 + 10 * 200;
  o.threads = static_cast<int>(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(GeneticAlgorithm().minimize(p, o).f);
  st.SetItemsProcessed(st.iterations() * 10);
}
BENCHMARK(BM_GaGenerations)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// One Ipopt polish as in ga>ipopt (its default budget) from the GA's best of
// paper-obstacle, seed 1 (the GA run once, outside the timing).
void BM_IpoptPolish(benchmark::State& st) {
  const auto& p = problem();
  RunOptions ga;
  ga.seed = 1;
  RunOptions o;
  o.x0 = GeneticAlgorithm().minimize(p, ga).x;
  const std::unique_ptr<Optimizer> ipopt = make_solver(default_registry(), "ipopt");
  long calls = 0;
  for (auto _ : st) {
    const Result r = ipopt->minimize(p, o);
    calls = r.evaluations.objective;
    benchmark::DoNotOptimize(r.f);
  }
  st.counters["objective_calls"] = static_cast<double>(calls);
}
BENCHMARK(BM_IpoptPolish)->Unit(benchmark::kMillisecond);

void BM_NewtonEuler3(benchmark::State& st) {
  const Robot& r = problem().scenario().robot;
  const double q[3] = {0.3, 0.8, -0.4}, qd[3] = {0.1, -0.2, 0.3}, qdd[3] = {1, -1, 0.5};
  double tau[3];
  for (auto _ : st) {
    inverse_dynamics(r, q, qd, qdd, tau);
    benchmark::DoNotOptimize(tau);
  }
}
BENCHMARK(BM_NewtonEuler3);

// What rank 0 of an MPI bench does with each record that arrives
// (src/runner/mpi.cpp): parse the JSON line, make the record, write it again as a
// runs.jsonl line. The record: ga on paper-obstacle, seed 1, budget 3000.
void BM_RecordIngest(benchmark::State& st) {
  bench::Config c;
  c.budget = 3000;
  const std::string line = bench::to_json(bench::execute_job(c, "paper-obstacle", "ga", 1)).dump();
  for (auto _ : st) {
    const std::string again = bench::to_json(bench::run_from_json(nlohmann::json::parse(line))).dump();
    benchmark::DoNotOptimize(again.data());
  }
  st.counters["bytes"] = static_cast<double>(line.size());
  st.SetBytesProcessed(static_cast<int64_t>(st.iterations() * line.size()));
}
BENCHMARK(BM_RecordIngest);

}  // namespace

BENCHMARK_MAIN();
