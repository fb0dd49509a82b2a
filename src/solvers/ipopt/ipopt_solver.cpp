#include "solvers/ipopt/ipopt_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <exception>
#include <functional>
#include <mutex>
#include <sstream>

#include "optimizers/smooth_tools.hpp"
#include "armplan/core/input_error.hpp"
#include "util/numbers.hpp"

namespace armplan {
namespace {

// What IpoptApplication::Initialize returns when it has read its options.
constexpr Ipopt::ApplicationReturnStatus kInitialized = Ipopt::Solve_Succeeded;

using Ipopt::Index;
using Ipopt::Number;

class Nlp final : public Ipopt::TNLP {
 public:
  enum class Hessian { lbfgs, differences, bfgs };
  Nlp(const Problem& p, std::vector<double> x0, long budget, std::function<long()> used,
      Hessian hessian)
      : p_(p), cache_(p), x0_(std::move(x0)), budget_(budget), used_(std::move(used)),
        hessian_(hessian) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = p_.dimension();
    m = p_.num_constraints();
    nnz_jac = n * m;  // dense
    nnz_h = hessian_ != Hessian::lbfgs ? n * (n + 1) / 2 : 0;  // lower triangle, or L-BFGS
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
  // hessian=differences: the Lagrangian's Hessian by differences of exact
  // gradients; hessian=bfgs: a dense damped BFGS approximation of it (below);
  // dense lower triangle.
  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda,
              bool, Index, Index* row, Index* col, Number* values) override {
    if (hessian_ == Hessian::lbfgs) return false;
    return guard([&] {
      if (!values) {
        for (Index i = 0, k = 0; i < n; ++i)
          for (Index j = 0; j <= i; ++j, ++k) {
            row[k] = i;
            col[k] = j;
          }
        return;
      }
      const std::vector<double> H = hessian_ == Hessian::differences
                                        ? lagrangian_hessian(p_, x, obj_factor, lambda)
                                        : bfgs_hessian(n, m, x, obj_factor, lambda);
      for (Index i = 0, k = 0; i < n; ++i)
        for (Index j = 0; j <= i; ++j, ++k) values[k] = H[static_cast<size_t>(i) * n + j];
    });
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    if (error_) return false;           // stop: an exception is waiting
    return used_() < budget_;           // stop at the budget
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    final_x_.assign(x, x + n);
    status_ = status;
  }

  std::exception_ptr error_;
  std::vector<double> final_x_;
  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  Index iterations_ = 0;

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
  // Damped BFGS (Powell's damping, as in SQP methods) on the Lagrangian
  // L = w F + lambda^T c between the iterates Ipopt asks the Hessian at: the
  // gradients are those Ipopt had evaluated there (the cache; a new
  // derivative call only when it does not hold them), so no extra calls.
  // A dense n x n matrix instead of Ipopt's L-BFGS: no low-rank solves.
  std::vector<double> bfgs_hessian(int n, int m, const double* x, double w, const double* lambda) {
    cache_.derivatives(x);
    const auto& J = cache_.jacobian;
    auto lagrangian_gradient = [&](const std::vector<double>& g, const std::vector<double>& jac) {
      std::vector<double> out(n);
      for (int i = 0; i < n; ++i) out[i] = w * g[i];
      for (int r = 0; r < m; ++r) {
        const double l = lambda[r];
        if (l == 0.0) continue;
        for (int i = 0; i < n; ++i) out[i] += l * jac[static_cast<size_t>(r) * n + i];
      }
      return out;
    };
    if (B_.empty()) {
      B_.assign(static_cast<size_t>(n) * n, 0.0);
      for (int i = 0; i < n; ++i) B_[static_cast<size_t>(i) * n + i] = 1.0;
    } else {
      const std::vector<double> g1 = lagrangian_gradient(cache_.gradient, J);
      const std::vector<double> g0 = lagrangian_gradient(prev_gradient_, prev_jacobian_);
      std::vector<double> sv(n), y(n), Bs(n, 0.0);
      double ss = 0, sy = 0, sBs = 0, yy = 0;
      for (int i = 0; i < n; ++i) {
        sv[i] = x[i] - prev_x_[i];
        y[i] = g1[i] - g0[i];
        ss += sv[i] * sv[i];
        sy += sv[i] * y[i];
        yy += y[i] * y[i];
      }
      if (ss > 1e-24) {
        if (!scaled_ && sy > 0) {  // the first step: B0 = (y'y / s'y) I
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) B_[static_cast<size_t>(i) * n + j] = i == j ? yy / sy : 0.0;
          scaled_ = true;
        }
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) Bs[i] += B_[static_cast<size_t>(i) * n + j] * sv[j];
        for (int i = 0; i < n; ++i) sBs += sv[i] * Bs[i];
        const double theta = sy >= 0.2 * sBs ? 1.0 : 0.8 * sBs / (sBs - sy);
        std::vector<double> r(n);
        double sr = 0;
        for (int i = 0; i < n; ++i) {
          r[i] = theta * y[i] + (1 - theta) * Bs[i];
          sr += sv[i] * r[i];
        }
        if (sBs > 0 && sr > 0)
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
              B_[static_cast<size_t>(i) * n + j] += r[i] * r[j] / sr - Bs[i] * Bs[j] / sBs;
      }
    }
    prev_x_.assign(x, x + n);
    prev_gradient_ = cache_.gradient;
    prev_jacobian_ = J;
    return B_;
  }

  const Problem& p_;
  SmoothCache cache_;
  std::vector<double> x0_;
  long budget_;
  std::function<long()> used_;
  Hessian hessian_;
  std::vector<double> B_, prev_x_, prev_gradient_, prev_jacobian_;
  bool scaled_ = false;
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

// What Ipopt printed when it refused an option, in one line: its valid range
// ("0 <= (3000) <= +inf": bounds and default), its valid settings, or the
// message of its exception ("Selected linear solver MA27 not available."),
// else its first line.
std::string ipopt_reason(const std::string& said) {
  std::istringstream in(said);
  std::string line, first, range, values, message;
  bool in_values = false;
  while (std::getline(in, line)) {
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (line.empty()) continue;
    if (first.empty()) first = line;
    if (line.find(" <= (") != std::string::npos || line.find(" < (") != std::string::npos) range = line;
    const std::string tag = " Exception message: ";
    if (message.empty() && line.rfind(tag, 0) == 0) message = line.substr(tag.size());
    if (line == "Valid Settings:") {
      in_values = true;
    } else if (in_values && line[0] == '\t') {
      values += (values.empty() ? "" : ", ") + line.substr(1, line.find(' ') - 1);
    } else {
      in_values = false;
    }
  }
  if (!range.empty()) return "valid: " + range + ", the default in parentheses";
  if (!values.empty()) return "valid: " + values;
  if (!message.empty()) return quote_value(message, 200);
  return first.empty() ? "Ipopt gave no reason" : quote_value(first, 200);
}

// An IpoptApplication that prints nothing to the console: what Ipopt says
// goes to `said` (warnings and errors; iteration output is not asked for).
Ipopt::SmartPtr<Ipopt::IpoptApplication> quiet_application(std::ostringstream& said) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  Ipopt::SmartPtr<Ipopt::StreamJournal> j = new Ipopt::StreamJournal("armplan", Ipopt::J_WARNING);
  j->SetOutputStream(&said);
  app->Jnlst()->AddJournal(Ipopt::GetRawPtr(j));
  app->RethrowNonIpoptException(true);
  return app;
}

// The smallest problem Ipopt can be given (min (x - 1)^2 on [0, 2]): solved
// with a parameter set's options, it tells the options that Ipopt accepts one
// by one but cannot run with (linear_solver=ma27 in Debian's build, which has
// MUMPS only) before any run is spent on them.
class TrialNlp final : public Ipopt::TNLP {
 public:
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = 1;
    m = nnz_jac = nnz_h = 0;
    style = TNLP::C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number*, Number*) override {
    xl[0] = 0;
    xu[0] = 2;
    return true;
  }
  bool get_starting_point(Index, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    x[0] = 0.5;
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = (x[0] - 1) * (x[0] - 1);
    return true;
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    g[0] = 2 * (x[0] - 1);
    return true;
  }
  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override {
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index, const Number*, const Number*, const Number*,
                         Index, const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {}
};

// Sets every option on `opts`; throws InputError naming the one Ipopt
// rejects and why (what Ipopt wrote to `said`).
void apply_options(Ipopt::OptionsList& opts, const Params& p, long budget, bool warm,
                   bool limited_memory, const std::ostringstream* said = nullptr) {
  auto need = [&](bool ok, const std::string& key, const std::string& value) {
    if (!ok)
      throw InputError("solver 'ipopt': parameter " + key + "=" + value +
                       ": Ipopt rejects the value" +
                       (said ? " (" + ipopt_reason(said->str()) + ")" : std::string()));
  };
  opts.SetIntegerValue("print_level", static_cast<int>(p.integer("print_level")));
  opts.SetStringValue("sb", "yes");
  opts.SetStringValue("hessian_approximation", limited_memory ? "limited-memory" : "exact");
  opts.SetNumericValue("tol", p.real("tol"));
  opts.SetNumericValue("acceptable_tol", p.real("acceptable_tol"));
  const long max_iter = p.integer("max_iter") > 0 ? p.integer("max_iter") : budget;
  opts.SetIntegerValue("max_iter", static_cast<int>(std::min<long>(max_iter, 2000000000L)));
  if (warm) {
    // A polish from a good point: a small fixed barrier parameter keeps the
    // iterates near the start (Ipopt's adaptive default with mu = 0.1
    // wanders off through the interior and may not come back in budget).
    opts.SetStringValue("mu_strategy", p.text("mu_strategy"));
    opts.SetNumericValue("mu_init", p.real("mu_init"));
  }
  opts.SetNumericValue("bound_relax_factor", 0.0);  // stay inside the gene bounds
  opts.SetStringValue("honor_original_bounds", "yes");
  for (const auto& [name, value] : p.with_prefix("option.")) {
    const std::string key = "option." + name;
    if (const auto i = parse_integer(value)) {
      // An integer option takes an int; a whole number for a Number option
      // is tried as one (Ipopt says which type an option has).
      const bool fits = *i >= INT_MIN && *i <= INT_MAX;
      need((fits && opts.SetIntegerValue(name, static_cast<int>(*i))) ||
               opts.SetNumericValue(name, static_cast<double>(*i)),
           key, value);
    } else if (const auto d = parse_real(value)) {
      need(opts.SetNumericValue(name, *d), key, value);
    } else {
      need(opts.SetStringValue(name, value), key, value);
    }
  }
}

// Debian's Ipopt with its sequential MUMPS is not safe to run concurrently
// in one process: the solver declares ThreadSafety::none and its callers
// schedule it (armplan bench runs one Ipopt run at a time). This guard, over
// the whole lifetime of every Ipopt object, turns a caller that breaks the
// contract into an error instead of a corrupted heap.
std::mutex ipopt_in_use;

class IpoptSolver final : public Optimizer {
 public:
  std::string name() const override { return "ipopt"; }
  long default_budget(const Problem&) const override { return 2000; }
  bool is_local() const override { return true; }
  ThreadSafety thread_safety() const override { return ThreadSafety::none; }
  std::vector<ParamSpec> parameters() const override {
    return {
        ParamSpec::real("tol", 1e-8, 1e-300, 1e10, "Ipopt's convergence tolerance"),
        ParamSpec::real("acceptable_tol", 1e-6, 1e-300, 1e10, "Ipopt's acceptable tolerance"),
        ParamSpec::integer("max_iter", 0, 0, 2'000'000'000, "iteration limit (0: the budget)"),
        ParamSpec::integer("print_level", 0, 0, 12, "Ipopt's output level"),
        ParamSpec::text("mu_strategy", "monotone", {"monotone", "adaptive"},
                        "barrier strategy from a start point"),
        ParamSpec::real("mu_init", 1e-4, 1e-300, 1e10, "initial barrier parameter from a start point"),
        ParamSpec::text("hessian", "lbfgs", {"lbfgs", "auto", "differences", "bfgs"},
                        "the Lagrangian's Hessian: lbfgs, Ipopt's limited-memory one; auto, bfgs "
                        "on a quarter of the budget and, where it ends unsolved or without a "
                        "verified improvement, lbfgs from the same start (the better kept); bfgs, a "
                        "dense damped BFGS update from the iterates' exact gradients (no extra "
                        "calls, no low-rank solves); differences, central differences of the "
                        "exact gradients (2n derivative calls each)"),
        ParamSpec::prefix("option.", "any Ipopt option by its name, e.g. option.linear_solver=mumps"),
    };
  }

 protected:
  void check(const Params& p) const override {
    std::unique_lock<std::mutex> lock(ipopt_in_use, std::try_to_lock);
    if (!lock) return;  // a run is in progress: its options were checked at its start
    std::ostringstream said;
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = quiet_application(said);
    // The trial problem has no Hessian: every hessian= is tried as L-BFGS.
    apply_options(*app->Options(), p, 100, true, true, &said);
    // Options that each pass but cannot run: a trial solve says so.
    if (app->Initialize("") != kInitialized)
      throw InputError("solver 'ipopt': Ipopt cannot start with these options (" +
                       ipopt_reason(said.str()) + ")");
    Ipopt::SmartPtr<Ipopt::TNLP> trial = new TrialNlp();
    const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(trial);
    if (st == Ipopt::Invalid_Option || st == Ipopt::Invalid_Problem_Definition ||
        st == Ipopt::Unrecoverable_Exception || st == Ipopt::NonIpopt_Exception_Thrown ||
        st == Ipopt::Insufficient_Memory || st == Ipopt::Internal_Error)
      throw InputError("solver 'ipopt': Ipopt cannot run with these options (" +
                       std::string(status_name(st)) + ": " + ipopt_reason(said.str()) + ")");
  }

  Outcome run(const Problem& problem, const RunContext& ctx) const override {
    std::unique_lock<std::mutex> in_use(ipopt_in_use, std::try_to_lock);
    if (!in_use)
      throw std::logic_error("ipopt: two runs at once in one process (its thread safety is "
                             "'none': schedule one Ipopt run at a time)");
    const int n = problem.dimension();
    std::vector<double> start(n);
    if (ctx.x0) {
      start = *ctx.x0;
    } else {
      for (int i = 0; i < n; ++i) start[i] = 0.5 * (problem.lower()[i] + problem.upper()[i]);
    }
    // The keep-start rule below compares paper fitness: two counted calls.
    const double f_start = problem.fitness(start.data());

    // One Ipopt solve from `start` with a given Hessian.
    struct Polish {
      std::vector<double> x;
      double f = INFINITY;
      Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
      int iterations = 0;
      Nlp::Hessian hessian = Nlp::Hessian::lbfgs;
    };
    auto polish = [&](Nlp::Hessian hessian, long budget) {
      Ipopt::SmartPtr<Nlp> nlp = new Nlp(problem, start, budget, ctx.used, hessian);
      Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
      apply_options(*app->Options(), params(), ctx.budget, ctx.x0.has_value(),
                    hessian == Nlp::Hessian::lbfgs);
      // Initialize(""): no ipopt.opt read from the current folder (a file
      // there would change every run unseen).
      if (app->Initialize("") != kInitialized)
        throw std::runtime_error("ipopt: initialisation failed");
      Polish out;
      out.hessian = hessian;
      out.status = app->OptimizeTNLP(nlp);
      if (nlp->error_) std::rethrow_exception(nlp->error_);
      out.x = nlp->final_x_;
      out.iterations = nlp->iterations_;
      // The start or Ipopt's final point: verified first, then paper fitness.
      if (!out.x.empty()) out.f = problem.fitness(out.x.data());
      return out;
    };
    auto solved = [](Ipopt::ApplicationReturnStatus s) {
      return s == Ipopt::Solve_Succeeded || s == Ipopt::Solved_To_Acceptable_Level;
    };
    const std::string h = params().text("hessian");  // a copy: params() is a temporary
    std::vector<Polish> tries;
    std::string msg;
    if (h == "auto") {
      // The dense BFGS first (fast where it works); where it ends unsolved
      // or without a verified improvement on the start, L-BFGS from the same
      // start with the rest of the budget, and the better of the two.
      // BFGS gets a quarter of what is left: where it fails it tends to creep
      // on with tiny steps until the budget ends (measured: benchmarks/README.md).
      const long left = ctx.budget - ctx.used();
      tries.push_back(polish(Nlp::Hessian::bfgs, ctx.used() + std::max(1L, left / 4)));
      const Polish& b = tries.back();
      const bool improved = pick_best(problem, {{&start, f_start}, {&b.x, b.f}}) == 1;
      if ((!solved(b.status) || !improved) && ctx.used() < ctx.budget) {
        msg = std::string("BFGS: Ipopt ") + status_name(b.status) + " after " +
              std::to_string(b.iterations) + " iterations" +
              (improved ? "" : ", no verified improvement") + "; then L-BFGS: ";
        tries.push_back(polish(Nlp::Hessian::lbfgs, ctx.budget));
      }
    } else {
      tries.push_back(polish(h == "differences" ? Nlp::Hessian::differences
                             : h == "bfgs"      ? Nlp::Hessian::bfgs
                                                : Nlp::Hessian::lbfgs,
                             ctx.budget));
    }
    std::vector<Candidate> candidates = {{&start, f_start}};
    for (const Polish& t : tries) candidates.push_back({&t.x, t.f});
    const size_t pick = pick_best(problem, candidates);
    // The status and iterations of the polish kept (the last one if the start is kept).
    const Polish& kept = tries[pick == 0 ? tries.size() - 1 : pick - 1];
    const Ipopt::ApplicationReturnStatus st = kept.status;
    Outcome out;
    out.x = pick == 0 ? start : kept.x;
    if (pick == 0 && !tries.back().x.empty()) out.end = tries.back().x;
    const double f = pick == 0 ? f_start : kept.f;
    msg += std::string("Ipopt ") + status_name(tries.back().status) + " after " +
           std::to_string(tries.back().iterations) + " iterations";
    if (tries.size() > 1 && pick == 1) msg += "; the BFGS point is kept (better)";
    if (pick == 0)
      msg += "; no verified improvement in paper fitness, start kept";
    else if (!(f < f_start))
      msg += "; the start fails verification, the verified polished point is kept";
    if (st == Ipopt::User_Requested_Stop || st == Ipopt::Maximum_Iterations_Exceeded)
      out.status = Status::budget_exhausted;
    else if (solved(st))
      out.status = Status::converged;
    else if (st == Ipopt::Search_Direction_Becomes_Too_Small)
      out.status = Status::stalled;
    else
      out.status = Status::failed;
    out.message = msg;
    auto record = std::make_shared<IpoptRecord>();
    for (const Polish& t : tries)
      record->solves.push_back({t.hessian == Nlp::Hessian::bfgs          ? "bfgs"
                                : t.hessian == Nlp::Hessian::differences ? "differences"
                                                                         : "lbfgs",
                                status_name(t.status), t.iterations, t.f});
    record->kept = static_cast<int>(pick) - 1;
    out.report = std::move(record);
    return out;
  }
};

}  // namespace

void register_ipopt(Registry& registry) {
  registry.add("ipopt",
               "Ipopt 3.11 on the smooth constrained form from the previous stage's best "
               "(L-BFGS Hessian, exact Jacobian); never worse than its start",
               {"ipopt"}, [](const std::string&) { return std::make_unique<IpoptSolver>(); });
}

}  // namespace armplan
