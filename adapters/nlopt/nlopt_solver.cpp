#include "adapters/nlopt/nlopt_solver.hpp"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <string>

#include "optimizers/smooth_tools.hpp"
#include "problem/scenario.hpp"

namespace armplan {
namespace {

enum class Form { fitness, constrained, penalty };

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

bool takes_constraints(const std::string& a) {
  return a == "GN_ISRES" || a == "GN_ORIG_DIRECT" || a == "GN_ORIG_DIRECT_L" ||
         a == "LN_COBYLA" || a == "LD_SLSQP" || a == "LD_MMA" || a == "LD_CCSAQ" ||
         starts_with(a, "AUGLAG") || a == "GN_AGS";
}
bool needs_local(const std::string& a) {
  return starts_with(a, "AUGLAG") || a.find("MLSL") != std::string::npos;
}
bool uses_gradient(const std::string& a) {
  return a[1] == 'D' || starts_with(a, "AUGLAG");
}

struct Context {
  const Problem* problem;
  Form form;
  double mu;
  SmoothCache cache;
  BestTracker tracker;
  nlopt_opt opt = nullptr;
  std::exception_ptr error;
  Context(const Problem& p, Form f, double m)
      : problem(&p), form(f), mu(m), cache(p), tracker(p) {}
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto* c = static_cast<Context*>(data);
  try {
    switch (c->form) {
      case Form::fitness: {
        double exact;
        const double f = c->problem->penalized_fitness(x, &exact);
        c->tracker.observe(x, exact);
        return f;
      }
      case Form::constrained: {
        if (grad) {
          c->cache.derivatives(x);
          std::copy(c->cache.gradient.begin(), c->cache.gradient.end(), grad);
        } else {
          c->cache.values(x);
        }
        c->tracker.observe_smooth(x, c->cache.objective, c->cache.max_violation());
        return c->cache.objective;
      }
      case Form::penalty: {
        const double v = quadratic_penalty(c->cache, x, c->mu, grad);
        c->tracker.observe_smooth(x, c->cache.objective, c->cache.max_violation());
        return v;
      }
    }
  } catch (...) {
    c->error = std::current_exception();
    nlopt_force_stop(c->opt);
  }
  return HUGE_VAL;
}

void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                 void* data) {
  auto* c = static_cast<Context*>(data);
  try {
    if (grad)
      c->cache.derivatives(x);
    else
      c->cache.values(x);
    std::copy(c->cache.constraints.begin(), c->cache.constraints.end(), result);
    if (grad) std::copy(c->cache.jacobian.begin(), c->cache.jacobian.end(), grad);
  } catch (...) {
    c->error = std::current_exception();
    nlopt_force_stop(c->opt);
    std::fill(result, result + m, HUGE_VAL);
  }
}

Status map_status(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED: return Status::converged;
    case NLOPT_MAXEVAL_REACHED:
    case NLOPT_MAXTIME_REACHED: return Status::budget_exhausted;
    case NLOPT_ROUNDOFF_LIMITED: return Status::stalled;  // not a failure: keep the point
    default: return Status::failed;
  }
}

class NloptSolver final : public Optimizer {
 public:
  NloptSolver(std::string full, std::string algo, nlopt_algorithm a)
      : full_(std::move(full)), algo_(std::move(algo)), a_(a) {}
  std::string name() const override { return full_; }
  long default_budget(const Problem&) const override { return 16200; }
  bool is_local() const override { return algo_[0] == 'L' || starts_with(algo_, "AUGLAG"); }

  Result minimize(const Problem& problem, const RunOptions& o) const override {
    const auto t0 = std::chrono::steady_clock::now();
    const EvalCounts before = problem.counts();
    const long budget = o.budget > 0 ? o.budget : default_budget(problem);
    const unsigned n = problem.dimension();
    const Form form = takes_constraints(algo_) ? Form::constrained
                      : uses_gradient(algo_)   ? Form::penalty
                                               : Form::fitness;
    Context ctx(problem, form, param_number(o, "mu", 1e4));
    nlopt_srand(o.seed);
    nlopt_opt opt = nlopt_create(a_, n);
    if (!opt) throw InputError("solver '" + full_ + "': NLopt cannot create this algorithm");
    ctx.opt = opt;
    nlopt_opt local = nullptr;
    struct Guard {
      nlopt_opt& a;
      nlopt_opt& b;
      ~Guard() {
        if (a) nlopt_destroy(a);
        if (b) nlopt_destroy(b);
      }
    } guard{opt, local};

    nlopt_set_lower_bounds(opt, problem.lower().data());
    nlopt_set_upper_bounds(opt, problem.upper().data());
    nlopt_set_min_objective(opt, objective, &ctx);
    if (form == Form::constrained) {
      const std::vector<double> tol(problem.num_constraints(), 1e-8);
      if (nlopt_add_inequality_mconstraint(opt, problem.num_constraints(), constraints, &ctx,
                                           tol.data()) < 0)
        throw std::runtime_error("solver '" + full_ + "': NLopt refused the constraints");
    }
    nlopt_set_maxeval(opt, static_cast<int>(std::min<long>(budget, 2000000000L)));
    const bool local_method = is_local();
    if (local_method) {
      nlopt_set_xtol_rel(opt, param_number(o, "xtol_rel", 1e-10));
      nlopt_set_ftol_rel(opt, param_number(o, "ftol_rel", 1e-12));
    }
    if (needs_local(algo_)) {
      const std::string lname =
          param_text(o, "local", starts_with(algo_, "AUGLAG") ? "LD_LBFGS" : "LN_SBPLX");
      const nlopt_algorithm la = nlopt_algorithm_from_string(lname.c_str());
      if (static_cast<int>(la) < 0)
        throw InputError("solver '" + full_ + "': parameter 'local': unknown NLopt algorithm '" +
                         lname + "'");
      local = nlopt_create(la, n);
      nlopt_set_xtol_rel(local, 1e-6);
      nlopt_set_ftol_rel(local, 1e-8);
      nlopt_set_maxeval(local, static_cast<int>(std::max<long>(50, budget / 10)));
      nlopt_set_local_optimizer(opt, local);
    }
    if (a_ == NLOPT_LD_MMA || a_ == NLOPT_LD_CCSAQ) {
      // NLopt solves MMA's dual (one variable per constraint: ~600 here) to
      // 1e-14 by default, which makes an outer iteration cost seconds; a looser
      // dual and a cap on inner iterations keep the method usable.
      nlopt_set_param(opt, "dual_ftol_rel", param_number(o, "dual_ftol_rel", 1e-8));
      nlopt_set_param(opt, "inner_maxeval", param_number(o, "inner_maxeval", 20));
    }
    if (a_ == NLOPT_GN_ISRES || a_ == NLOPT_GN_ESCH || a_ == NLOPT_GN_CRS2_LM)
      nlopt_set_population(opt, static_cast<unsigned>(param_integer(o, "population", 0)));

    // Start: x0; else, for a local method, the best of 100 uniform samples;
    // else (global methods, which ignore it mostly) the centre of the bounds.
    std::vector<double> x(n);
    if (o.x0) {
      x = *o.x0;
    } else if (local_method) {
      x = sampled_start(problem, o.seed);
    } else {
      for (unsigned i = 0; i < n; ++i) x[i] = 0.5 * (problem.lower()[i] + problem.upper()[i]);
    }
    for (unsigned i = 0; i < n; ++i)
      x[i] = std::clamp(x[i], problem.lower()[i], problem.upper()[i]);
    if (o.x0 || local_method) ctx.tracker.observe(x.data(), problem.fitness(x.data()));
    if (form == Form::fitness) {  // the start's evaluations come out of the budget
      const long used = problem.counts().fitness - before.fitness;
      nlopt_set_maxeval(opt, static_cast<int>(std::max(1L, std::min<long>(budget - used, 2000000000L))));
    }
    double fval = HUGE_VAL;
    const nlopt_result code = nlopt_optimize(opt, x.data(), &fval);
    if (ctx.error) std::rethrow_exception(ctx.error);

    Result r;
    r.solver = full_;
    r.budget = budget;
    // NLopt's final point, then the best point ever evaluated.
    if (form != Form::fitness) {
      const double f = problem.fitness(x.data());
      r.x = x;
      r.f = f;
    }
    ctx.tracker.fill(r);
    if (r.x.empty()) {
      r.x = x;
      r.f = problem.fitness(x.data());
    }
    r.status = map_status(code);
    if (!std::isfinite(r.f)) r.status = Status::infeasible;
    r.message = std::string("NLopt ") + nlopt_result_to_string(code) + " (" +
                std::to_string(static_cast<int>(code)) + ")" +
                (form == Form::constrained ? ", constrained form"
                 : form == Form::penalty   ? ", quadratic penalty form"
                                           : ", paper fitness");
    r.evaluations = problem.counts() - before;
    r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

 private:
  std::string full_, algo_;
  nlopt_algorithm a_;
};

}  // namespace

void register_nlopt(Registry& registry) {
  registry.add("nlopt:",
               "NLopt by algorithm name; constrained form where the method takes "
               "constraints, else the paper fitness (derivative-free) or a penalty (LD_)",
               {"nlopt:GN_DIRECT_L", "nlopt:GN_CRS2_LM", "nlopt:GN_ISRES", "nlopt:GN_ESCH",
                "nlopt:GN_MLSL_LDS", "nlopt:LN_COBYLA", "nlopt:LN_BOBYQA", "nlopt:LN_NELDERMEAD",
                "nlopt:LN_SBPLX", "nlopt:LD_SLSQP", "nlopt:LD_MMA", "nlopt:LD_CCSAQ",
                "nlopt:LD_LBFGS", "nlopt:AUGLAG"},
               [](const std::string& full) -> std::unique_ptr<Optimizer> {
                 const std::string algo = full.substr(6);
                 const nlopt_algorithm a = nlopt_algorithm_from_string(algo.c_str());
                 if (static_cast<int>(a) < 0)
                   throw InputError("unknown NLopt algorithm '" + algo + "' in solver '" + full +
                                    "' (use NLopt's name without NLOPT_, e.g. nlopt:LN_COBYLA)");
                 return std::make_unique<NloptSolver>(full, algo, a);
               });
}

}  // namespace armplan
