#include "solvers/ceres/ceres_solver.hpp"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <glog/logging.h>

#include <algorithm>
#include <mutex>
#include <cmath>
#include <exception>

#include "optimizers/smooth_tools.hpp"

namespace armplan {
namespace {

class Penalized final : public ceres::FirstOrderFunction {
 public:
  Penalized(const Problem& p, SmoothCache& cache, double mu) : p_(p), cache_(cache), mu_(mu) {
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
      if (gradient)
        for (int i = 0; i < n; ++i) gradient[i] = gx[i] * half_[i] * std::cos(y[i]);
      return std::isfinite(*cost);
    } catch (...) {
      if (!error) error = std::current_exception();
      return false;
    }
  }
  void to_x(const double* y, double* x) const {  // clamped: m + h may round past a bound
    for (int i = 0; i < p_.dimension(); ++i)
      x[i] = std::clamp(mid_[i] + half_[i] * std::sin(y[i]), p_.lower()[i], p_.upper()[i]);
  }
  void to_y(const double* x, double* y) const {
    for (int i = 0; i < p_.dimension(); ++i)
      y[i] = half_[i] > 0 ? std::asin(std::clamp((x[i] - mid_[i]) / half_[i], -1.0, 1.0)) : 0.0;
  }
  mutable std::exception_ptr error;

 private:
  const Problem& p_;
  SmoothCache& cache_;
  double mu_;
  std::vector<double> mid_, half_;
};

class BudgetStop final : public ceres::IterationCallback {
 public:
  BudgetStop(const Penalized& f, const RunContext& ctx, long limit)
      : f_(f), ctx_(ctx), limit_(limit) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (f_.error) return ceres::SOLVER_ABORT;
    return ctx_.used() >= limit_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const Penalized& f_;
  const RunContext& ctx_;
  long limit_;
};

class CeresSolver final : public Optimizer {
 public:
  CeresSolver(std::string name, ceres::LineSearchDirectionType dir)
      : name_(std::move(name)), dir_(dir) {
    // Ceres logs through glog: its warnings ("Restarting non-linear conjugate
    // gradients") would flood stderr; keep errors only. Set once, before any
    // run, never from a run's thread.
    static std::once_flag once;
    std::call_once(once, [] { FLAGS_minloglevel = std::max(FLAGS_minloglevel, 2); });
  }
  std::string name() const override { return name_; }
  long default_budget(const Problem&) const override { return 2000; }
  bool is_local() const override { return true; }
  std::vector<ParamSpec> parameters() const override {
    return {
        ParamSpec::real("mu_max", 1e6, 10, 1e12, "last penalty weight (10, 100, ... up to it)"),
        ParamSpec::integer("max_iterations", 10000, 1, 100'000'000, "iterations per penalty stage"),
        ParamSpec::real("function_tolerance", 1e-12, 0, 1, "Ceres' function tolerance"),
        ParamSpec::real("gradient_tolerance", 1e-10, 0, 1, "Ceres' gradient tolerance"),
    };
  }

 protected:
  Outcome run(const Problem& problem, const RunContext& ctx) const override {
    const Params prm = params();
    const int n = problem.dimension();
    SmoothCache cache(problem);
    // Start: x0, else the best of 100 uniform samples (counted, in the budget).
    std::vector<double> x = ctx.x0 ? *ctx.x0 : sampled_start(problem, ctx.seed);
    const long base = ctx.used();
    const double mu_max = prm.real("mu_max");
    std::vector<double> mus;
    for (double mu = 10; mu <= mu_max * 1.0001; mu *= 10) mus.push_back(mu);
    std::string last;
    ceres::TerminationType term = ceres::CONVERGENCE;
    for (size_t k = 0; k < mus.size(); ++k) {
      auto* f = new Penalized(problem, cache, mus[k]);
      ceres::GradientProblem gp(f);  // takes ownership
      std::vector<double> y(n);
      f->to_y(x.data(), y.data());
      ceres::GradientProblemSolver::Options opt;
      opt.line_search_direction_type = dir_;
      opt.max_num_iterations = static_cast<int>(prm.integer("max_iterations"));
      opt.function_tolerance = prm.real("function_tolerance");
      opt.gradient_tolerance = prm.real("gradient_tolerance");
      opt.parameter_tolerance = 1e-12;
      opt.logging_type = ceres::SILENT;
      // The stages share what the start left of the budget evenly.
      BudgetStop stop(*f, ctx,
                      base + static_cast<long>((ctx.budget - base) * double(k + 1) / mus.size()));
      opt.callbacks.push_back(&stop);
      std::string why;
      if (!opt.IsValid(&why)) throw InputError(name_ + ": " + why);
      ceres::GradientProblemSolver::Summary summary;
      ceres::Solve(opt, gp, y.data(), &summary);
      if (f->error) std::rethrow_exception(f->error);
      f->to_x(y.data(), x.data());
      last = summary.message;
      term = summary.termination_type;
      if (ctx.used() >= ctx.budget) break;
    }
    // The answer: the constraint-satisfying point with the lowest objective
    // seen, else the last iterate (penalty iterates end a hair outside).
    Outcome out;
    out.x = cache.incumbent().empty() ? x : cache.incumbent();
    out.status = term == ceres::CONVERGENCE     ? Status::converged
                 : term == ceres::USER_SUCCESS   ? Status::budget_exhausted
                 : term == ceres::NO_CONVERGENCE ? Status::budget_exhausted
                                                 : Status::failed;
    out.message = "Ceres (" + std::to_string(mus.size()) + " penalty stages): " + last;
    return out;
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
