#include "adapters/ipopt/ipopt_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>

#include "optimizers/smooth_tools.hpp"
#include "problem/scenario.hpp"

namespace armplan {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class Nlp final : public Ipopt::TNLP {
 public:
  Nlp(const Problem& p, std::vector<double> x0, long budget)
      : p_(p), cache_(p), tracker_(p), x0_(std::move(x0)), budget_(budget),
        base_(p.counts().objective) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = p_.dimension();
    m = p_.num_constraints();
    nnz_jac = n * m;  // dense
    nnz_h = 0;        // limited-memory Hessian
    style = TNLP::C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl,
                       Number* gu) override {
    std::copy(p_.lower().begin(), p_.lower().end(), xl);
    std::copy(p_.upper().begin(), p_.upper().end(), xu);
    std::fill(gl, gl + m, -2e19);  // c(x) <= 0
    std::fill(gu, gu + m, 0.0);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index,
                          bool, Number*) override {
    if (init_x) std::copy(x0_.begin(), x0_.end(), x);
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    return guard([&] {
      cache_.values(x);
      f = cache_.objective;
      tracker_.observe_smooth(x, cache_.objective, cache_.max_violation());
    });
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    return guard([&] {
      cache_.derivatives(x);
      std::copy(cache_.gradient.begin(), cache_.gradient.end(), g);
    });
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    return guard([&] {
      cache_.values(x);
      std::copy(cache_.constraints.begin(), cache_.constraints.end(), g);
    });
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* row, Index* col,
                  Number* values) override {
    return guard([&] {
      if (!values) {
        for (Index r = 0, k = 0; r < m; ++r)
          for (Index i = 0; i < n; ++i, ++k) {
            row[k] = r;
            col[k] = i;
          }
        return;
      }
      cache_.derivatives(x);
      std::copy(cache_.jacobian.begin(), cache_.jacobian.end(), values);
    });
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    if (error_) return false;           // stop: an exception is waiting
    return used() < budget_;            // stop at the budget
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    final_x_.assign(x, x + n);
    status_ = status;
  }

  long used() const { return p_.counts().objective - base_; }
  std::exception_ptr error_;
  std::vector<double> final_x_;
  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  Index iterations_ = 0;
  BestTracker& tracker() { return tracker_; }

 private:
  template <typename F>
  bool guard(F&& f) {
    try {
      f();
      return true;
    } catch (...) {
      if (!error_) error_ = std::current_exception();
      return false;
    }
  }
  const Problem& p_;
  SmoothCache cache_;
  BestTracker tracker_;
  std::vector<double> x0_;
  long budget_;
  long base_;
};

const char* status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: return "Ipopt_Internal_Error";
  }
}

class IpoptSolver final : public Optimizer {
 public:
  std::string name() const override { return "ipopt"; }
  long default_budget(const Problem&) const override { return 2000; }
  bool is_local() const override { return true; }

  Result minimize(const Problem& problem, const RunOptions& o) const override {
    const auto t0 = std::chrono::steady_clock::now();
    const EvalCounts before = problem.counts();
    const long budget = o.budget > 0 ? o.budget : default_budget(problem);
    const int n = problem.dimension();
    std::vector<double> start(n);
    if (o.x0) {
      start = *o.x0;
    } else {
      for (int i = 0; i < n; ++i) start[i] = 0.5 * (problem.lower()[i] + problem.upper()[i]);
    }
    for (int i = 0; i < n; ++i) start[i] = std::clamp(start[i], problem.lower()[i], problem.upper()[i]);
    const double f_start = problem.fitness(start.data());

    Ipopt::SmartPtr<Nlp> nlp = new Nlp(problem, start, budget);
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    auto& opts = *app->Options();
    opts.SetIntegerValue("print_level", static_cast<int>(param_integer(o, "print_level", 0)));
    opts.SetStringValue("sb", "yes");
    opts.SetStringValue("hessian_approximation", "limited-memory");
    opts.SetNumericValue("tol", param_number(o, "tol", 1e-8));
    opts.SetNumericValue("acceptable_tol", param_number(o, "acceptable_tol", 1e-6));
    opts.SetIntegerValue("max_iter", static_cast<int>(param_integer(o, "max_iter", budget)));
    if (o.x0) {
      // A polish from a good point: a small fixed barrier parameter keeps the
      // iterates near the start (Ipopt's adaptive default with mu = 0.1
      // wanders off through the interior and may not come back in budget).
      opts.SetStringValue("mu_strategy", param_text(o, "mu_strategy", "monotone"));
      opts.SetNumericValue("mu_init", param_number(o, "mu_init", 1e-4));
    }
    opts.SetNumericValue("bound_relax_factor", 0.0);  // stay inside the gene bounds
    opts.SetStringValue("honor_original_bounds", "yes");
    for (const auto& [key, value] : o.params) {
      if (key.rfind("ipopt.", 0) != 0) continue;
      const std::string name = key.substr(6);
      bool ok;
      char* end = nullptr;
      const long iv = std::strtol(value.c_str(), &end, 10);
      if (end && *end == '\0' && !value.empty()) {
        ok = opts.SetIntegerValue(name, static_cast<int>(iv)) ||
             opts.SetNumericValue(name, static_cast<double>(iv));
      } else {
        const double dv = std::strtod(value.c_str(), &end);
        ok = (end && *end == '\0' && !value.empty()) ? opts.SetNumericValue(name, dv)
                                                      : opts.SetStringValue(name, value);
      }
      if (!ok)
        throw InputError("solver parameter '" + key + "': Ipopt rejects the value '" + value + "'");
    }
    if (app->Initialize() != Ipopt::Solve_Succeeded)
      throw std::runtime_error("ipopt: initialisation failed");
    // Ipopt with Debian's sequential MUMPS is not safe to run concurrently in
    // one process: parallel runs (armplan bench) take turns here.
    static std::mutex ipopt_mutex;
    Ipopt::ApplicationReturnStatus st;
    double waited_s = 0;  // time spent waiting for another run's solve
    {
      const auto w0 = std::chrono::steady_clock::now();
      std::lock_guard<std::mutex> lock(ipopt_mutex);
      waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      st = app->OptimizeTNLP(nlp);
    }
    if (nlp->error_) std::rethrow_exception(nlp->error_);

    Result r;
    r.solver = name();
    r.budget = budget;
    // Candidates: the start, Ipopt's final point, the best feasible iterate.
    Result tracked;
    nlp->tracker().fill(tracked);
    const std::vector<double>& fin = nlp->final_x_;
    const double f_final = fin.empty() ? INFINITY : problem.fitness(fin.data());
    const size_t pick = pick_best(problem, {{&start, f_start}, {&fin, f_final},
                                            {&tracked.x, tracked.f}});
    const std::vector<double>& chosen = pick == 0 ? start : pick == 1 ? fin : tracked.x;
    r.x = chosen;
    r.f = pick == 0 ? f_start : pick == 1 ? f_final : tracked.f;
    r.history = tracked.history;
    const bool solved = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
    std::string msg = std::string("Ipopt ") + status_name(st) + " after " +
                      std::to_string(nlp->iterations_) + " iterations";
    if (pick == 0)
      msg += "; no verified improvement in paper fitness, start kept";
    else if (!(r.f < f_start))
      msg += "; the start fails verification, the verified polished point is kept";
    if (st == Ipopt::User_Requested_Stop)
      r.status = Status::budget_exhausted;
    else if (st == Ipopt::Maximum_Iterations_Exceeded)
      r.status = Status::budget_exhausted;
    else if (solved)
      r.status = Status::converged;
    else if (st == Ipopt::Search_Direction_Becomes_Too_Small)
      r.status = Status::stalled;
    else
      r.status = Status::failed;
    if (!std::isfinite(r.f)) r.status = Status::infeasible;
    r.message = msg;
    r.evaluations = problem.counts() - before;
    // Wall time of the solve itself, without the wait for the lock.
    r.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - waited_s;
    if (waited_s > 1e-3) r.message += "; waited " + std::to_string(waited_s) + " s for the Ipopt lock";
    return r;
  }
};

}  // namespace

void register_ipopt(Registry& registry) {
  registry.add("ipopt",
               "Ipopt 3.11 on the smooth constrained form from the previous stage's best "
               "(L-BFGS Hessian, autodiff Jacobian); never worse than its start",
               {"ipopt"}, [](const std::string&) { return std::make_unique<IpoptSolver>(); });
}

}  // namespace armplan
