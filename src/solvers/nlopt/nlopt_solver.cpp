#include "solvers/nlopt/nlopt_solver.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>
#include <string>

#include "optimizers/smooth_tools.hpp"

namespace armplan {
namespace {

enum class Form { fitness, constrained, penalty };

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

// An NLopt algorithm by its name without NLOPT_ ("LN_COBYLA"), looked up in
// NLopt's own table: nlopt_algorithm_from_string returns -1 for an unknown
// name, which is not a value of the enum (UB to read in C++; UBSan says so).
std::optional<nlopt_algorithm> algorithm_named(const std::string& name) {
  for (int i = 0; i < NLOPT_NUM_ALGORITHMS; ++i) {
    const auto a = static_cast<nlopt_algorithm>(i);
    if (name == nlopt_algorithm_to_string(a)) return a;
  }
  return std::nullopt;
}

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
  nlopt_opt opt = nullptr;
  std::exception_ptr error;
  bool trial = false;  // check_problem: stop at the first call, evaluate nothing
  Context(const Problem& p, Form f, double m) : problem(&p), form(f), mu(m), cache(p) {}
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto* c = static_cast<Context*>(data);
  if (c->trial) {
    nlopt_force_stop(c->opt);
    return 0;
  }
  try {
    switch (c->form) {
      case Form::fitness: return c->problem->penalized_fitness(x);
      case Form::constrained: {
        if (grad) {
          c->cache.derivatives(x);
          std::copy(c->cache.gradient.begin(), c->cache.gradient.end(), grad);
        } else {
          c->cache.values(x);
        }
        return c->cache.objective;
      }
      case Form::penalty: return quadratic_penalty(c->cache, x, c->mu, grad);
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
  if (c->trial) {
    nlopt_force_stop(c->opt);
    std::fill(result, result + m, 0.0);
    return;
  }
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

  std::vector<ParamSpec> parameters() const override {
    std::vector<ParamSpec> p;
    if (form() == Form::penalty)
      p.push_back(ParamSpec::real("mu", 1e4, 1e-6, 1e12, "quadratic penalty weight"));
    if (is_local()) {
      p.push_back(ParamSpec::real("xtol_rel", 1e-10, 0, 1, "relative tolerance on x"));
      p.push_back(ParamSpec::real("ftol_rel", 1e-12, 0, 1, "relative tolerance on f"));
    }
    if (needs_local(algo_))
      p.push_back(ParamSpec::text("local", starts_with(algo_, "AUGLAG") ? "LD_LBFGS" : "LN_SBPLX",
                                  {}, "NLopt algorithm of the local search (NLopt's name)"));
    if (a_ == NLOPT_LD_MMA || a_ == NLOPT_LD_CCSAQ) {
      p.push_back(ParamSpec::real("dual_ftol_rel", 1e-8, 0, 1, "tolerance of MMA's dual problem"));
      p.push_back(ParamSpec::integer("inner_maxeval", 20, 0, 1'000'000,
                                     "inner iterations of MMA per outer one (0: no limit)"));
    }
    if (a_ == NLOPT_GN_ISRES || a_ == NLOPT_GN_ESCH || a_ == NLOPT_GN_CRS2_LM)
      p.push_back(ParamSpec::integer("population", 0, 0, 1'000'000,
                                     "population (0: NLopt's default)"));
    return p;
  }

 protected:
  void check(const Params& p) const override {
    if (needs_local(algo_) && !algorithm_named(p.text("local")))
      throw InputError("solver '" + full_ + "': parameter local=" + p.text("local") +
                       ": unknown NLopt algorithm");
  }

  Outcome run(const Problem& problem, const RunContext& ctx) const override {
    return solve(problem, ctx, false);
  }

 public:
  // The run's set-up on this problem, and NLopt's optimize stopped at its
  // first call: NLOPT_INVALID_ARGS comes before any call.
  void check_problem(const Problem& problem) const override {
    RunContext ctx;
    ctx.budget = 1;
    ctx.used = [] { return 0L; };
    ctx.calls = [] { return CallCounts{}; };
    solve(problem, ctx, true);
  }

 private:
  Outcome solve(const Problem& problem, const RunContext& ctx, bool trial) const {
    const Params prm = params();
    const unsigned n = problem.dimension();
    const Form f = form();
    Context c(problem, f, f == Form::penalty ? prm.real("mu") : 0.0);
    c.trial = trial;
    if (!trial) nlopt_srand(ctx.seed);
    nlopt_opt opt = nlopt_create(a_, n);
    if (!opt) throw InputError("solver '" + full_ + "': NLopt cannot create this algorithm");
    c.opt = opt;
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
    nlopt_set_min_objective(opt, objective, &c);
    if (f == Form::constrained) {
      const std::vector<double> tol(problem.num_constraints(), 1e-8);
      if (nlopt_add_inequality_mconstraint(opt, problem.num_constraints(), constraints, &c,
                                           tol.data()) < 0)
        throw std::runtime_error("solver '" + full_ + "': NLopt refused the constraints");
    }
    if (is_local()) {
      nlopt_set_xtol_rel(opt, prm.real("xtol_rel"));
      nlopt_set_ftol_rel(opt, prm.real("ftol_rel"));
    }
    if (needs_local(algo_)) {
      local = nlopt_create(*algorithm_named(prm.text("local")), n);
      nlopt_set_xtol_rel(local, 1e-6);
      nlopt_set_ftol_rel(local, 1e-8);
      nlopt_set_maxeval(local, static_cast<int>(std::max<long>(50, ctx.budget / 10)));
      nlopt_set_local_optimizer(opt, local);
    }
    if (a_ == NLOPT_LD_MMA || a_ == NLOPT_LD_CCSAQ) {
      // NLopt solves MMA's dual (one variable per constraint: ~600 here) to
      // 1e-14 by default, which makes an outer iteration cost seconds; a looser
      // dual and a cap on inner iterations keep the method usable.
      nlopt_set_param(opt, "dual_ftol_rel", prm.real("dual_ftol_rel"));
      nlopt_set_param(opt, "inner_maxeval", static_cast<double>(prm.integer("inner_maxeval")));
    }
    if (a_ == NLOPT_GN_ISRES || a_ == NLOPT_GN_ESCH || a_ == NLOPT_GN_CRS2_LM)
      nlopt_set_population(opt, static_cast<unsigned>(prm.integer("population")));

    // Start: x0; else, for a local method, the best of 100 uniform samples;
    // else (global methods, which ignore it mostly) the centre of the bounds.
    std::vector<double> x(n);
    if (ctx.x0) {
      x = *ctx.x0;
    } else if (is_local() && !trial) {
      x = sampled_start(problem, ctx.seed);
    } else {
      for (unsigned i = 0; i < n; ++i) x[i] = 0.5 * (problem.lower()[i] + problem.upper()[i]);
    }
    // The budget is in problem calls: the start's samples come out of it.
    nlopt_set_maxeval(opt, static_cast<int>(std::clamp<long>(ctx.budget - ctx.used(), 1, 2000000000L)));
    double fval = HUGE_VAL;
    const nlopt_result code = nlopt_optimize(opt, x.data(), &fval);
    if (c.error) std::rethrow_exception(c.error);
    // Arguments NLopt refuses before any call (an algorithm this build lacks,
    // or one that cannot take this problem or its form; Debian's NLopt gives
    // no message for GN_AGS or GD_STOGO): an error of the input, not a
    // failed run.
    if (code == NLOPT_INVALID_ARGS) {
      const char* why = nlopt_get_errmsg(opt);
      throw InputError("solver '" + full_ + "': NLopt refuses the problem (NLOPT_INVALID_ARGS" +
                       (why && *why ? std::string(": ") + why : std::string()) + ")");
    }

    Outcome out;
    // NLopt's best point; on the penalty form, the constraint-satisfying
    // point with the lowest objective it evaluated, if any.
    out.x = f == Form::penalty && !c.cache.incumbent().empty() ? c.cache.incumbent() : x;
    out.status = map_status(code);
    out.message = std::string("NLopt ") + nlopt_result_to_string(code) + " (" +
                  std::to_string(static_cast<int>(code)) + ")" +
                  (f == Form::constrained ? ", constrained form"
                   : f == Form::penalty   ? ", quadratic penalty form"
                                          : ", paper fitness");
    return out;
  }

  Form form() const {
    return takes_constraints(algo_) ? Form::constrained
           : uses_gradient(algo_)   ? Form::penalty
                                    : Form::fitness;
  }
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
                 const std::optional<nlopt_algorithm> a = algorithm_named(algo);
                 if (!a)
                   throw InputError("unknown NLopt algorithm '" + algo + "' in solver '" + full +
                                    "' (use NLopt's name without NLOPT_, e.g. nlopt:LN_COBYLA)");
                 return std::make_unique<NloptSolver>(full, algo, *a);
               });
}

}  // namespace armplan
