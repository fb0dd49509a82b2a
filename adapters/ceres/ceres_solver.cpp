#include "adapters/ceres/ceres_solver.hpp"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <glog/logging.h>

#include <chrono>
#include <cmath>
#include <exception>

#include "optimizers/smooth_tools.hpp"
#include "problem/scenario.hpp"

namespace armplan {
namespace {

class Penalized final : public ceres::FirstOrderFunction {
 public:
  Penalized(const Problem& p, SmoothCache& cache, BestTracker& tracker, double mu, long base)
      : p_(p), cache_(cache), tracker_(tracker), mu_(mu), base_(base) {
    const int n = p.dimension();
    for (int i = 0; i < n; ++i) {
      mid_.push_back(0.5 * (p.lower()[i] + p.upper()[i]));
      half_.push_back(0.5 * (p.upper()[i] - p.lower()[i]));
    }
  }
  int NumParameters() const override { return p_.dimension(); }
  bool Evaluate(const double* y, double* cost, double* gradient) const override {
    try {
      const int n = p_.dimension();
      std::vector<double> x(n), gx(n);
      to_x(y, x.data());
      *cost = quadratic_penalty(cache_, x.data(), mu_, gradient ? gx.data() : nullptr);
      tracker_.observe_smooth(x.data(), cache_.objective, cache_.max_violation());
      if (gradient)
        for (int i = 0; i < n; ++i) gradient[i] = gx[i] * half_[i] * std::cos(y[i]);
      return std::isfinite(*cost);
    } catch (...) {
      if (!error) error = std::current_exception();
      return false;
    }
  }
  void to_x(const double* y, double* x) const {
    for (int i = 0; i < p_.dimension(); ++i) x[i] = mid_[i] + half_[i] * std::sin(y[i]);
  }
  void to_y(const double* x, double* y) const {
    for (int i = 0; i < p_.dimension(); ++i)
      y[i] = half_[i] > 0 ? std::asin(std::clamp((x[i] - mid_[i]) / half_[i], -1.0, 1.0)) : 0.0;
  }
  long used() const { return p_.counts().objective - base_; }
  mutable std::exception_ptr error;

 private:
  const Problem& p_;
  SmoothCache& cache_;
  BestTracker& tracker_;
  double mu_;
  long base_;
  std::vector<double> mid_, half_;
};

class BudgetStop final : public ceres::IterationCallback {
 public:
  BudgetStop(const Penalized& f, long limit) : f_(f), limit_(limit) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (f_.error) return ceres::SOLVER_ABORT;
    return f_.used() >= limit_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const Penalized& f_;
  long limit_;
};

class CeresSolver final : public Optimizer {
 public:
  CeresSolver(std::string name, ceres::LineSearchDirectionType dir)
      : name_(std::move(name)), dir_(dir) {}
  std::string name() const override { return name_; }
  long default_budget(const Problem&) const override { return 2000; }
  bool is_local() const override { return true; }

  Result minimize(const Problem& problem, const RunOptions& o) const override {
    // Ceres logs through glog: its warnings ("Restarting non-linear conjugate
    // gradients") would flood stderr; keep errors only.
    FLAGS_minloglevel = std::max(FLAGS_minloglevel, 2);
    const auto t0 = std::chrono::steady_clock::now();
    const EvalCounts before = problem.counts();
    const long budget = o.budget > 0 ? o.budget : default_budget(problem);
    const int n = problem.dimension();
    SmoothCache cache(problem);
    BestTracker tracker(problem);
    std::vector<double> x = o.x0 ? *o.x0 : sampled_start(problem, o.seed);
    for (int i = 0; i < n; ++i) x[i] = std::clamp(x[i], problem.lower()[i], problem.upper()[i]);
    tracker.observe(x.data(), problem.fitness(x.data()));
    const long base = problem.counts().objective;
    const double mu_max = param_number(o, "mu_max", 1e6);
    std::vector<double> mus;
    for (double mu = 10; mu <= mu_max * 1.0001; mu *= 10) mus.push_back(mu);
    if (mus.empty()) mus.push_back(mu_max);
    std::string last;
    ceres::TerminationType term = ceres::CONVERGENCE;
    for (size_t k = 0; k < mus.size(); ++k) {
      auto* f = new Penalized(problem, cache, tracker, mus[k], base);
      ceres::GradientProblem gp(f);  // takes ownership
      std::vector<double> y(n);
      f->to_y(x.data(), y.data());
      ceres::GradientProblemSolver::Options opt;
      opt.line_search_direction_type = dir_;
      opt.max_num_iterations = static_cast<int>(param_integer(o, "max_iterations", 10000));
      opt.function_tolerance = param_number(o, "function_tolerance", 1e-12);
      opt.gradient_tolerance = param_number(o, "gradient_tolerance", 1e-10);
      opt.parameter_tolerance = 1e-12;
      opt.logging_type = ceres::SILENT;
      BudgetStop stop(*f, static_cast<long>(budget * double(k + 1) / mus.size()));
      opt.callbacks.push_back(&stop);
      std::string why;
      if (!opt.IsValid(&why)) throw InputError(name_ + ": " + why);
      ceres::GradientProblemSolver::Summary summary;
      ceres::Solve(opt, gp, y.data(), &summary);
      if (f->error) std::rethrow_exception(f->error);
      f->to_x(y.data(), x.data());
      last = summary.message;
      term = summary.termination_type;
      if (f->used() >= budget) break;
    }
    Result r;
    r.solver = name_;
    r.budget = budget;
    r.x = x;
    r.f = problem.fitness(x.data());
    tracker.fill(r);
    r.status = term == ceres::CONVERGENCE ? Status::converged
               : term == ceres::USER_SUCCESS ? Status::budget_exhausted
               : term == ceres::NO_CONVERGENCE ? Status::budget_exhausted
                                               : Status::failed;
    if (!std::isfinite(r.f)) r.status = Status::infeasible;
    r.message = "Ceres (" + std::to_string(mus.size()) + " penalty stages): " + last;
    r.evaluations = problem.counts() - before;
    r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

 private:
  std::string name_;
  ceres::LineSearchDirectionType dir_;
};

}  // namespace

void register_ceres(Registry& registry) {
  const char* d = "Ceres GradientProblemSolver on a quadratic-penalty form, sin bound transform";
  registry.add("ceres:lbfgs", d, {"ceres:lbfgs"}, [](const std::string& n) {
    return std::make_unique<CeresSolver>(n, ceres::LBFGS);
  });
  registry.add("ceres:bfgs", d, {"ceres:bfgs"}, [](const std::string& n) {
    return std::make_unique<CeresSolver>(n, ceres::BFGS);
  });
  registry.add("ceres:ncg", d, {"ceres:ncg"}, [](const std::string& n) {
    return std::make_unique<CeresSolver>(n, ceres::NONLINEAR_CONJUGATE_GRADIENT);
  });
}

}  // namespace armplan
