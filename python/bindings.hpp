// The parts of armplan._core (python/module.cpp) that its binding files
// share: array conversions, the budget's exception, armplan.Problem.
#pragma once

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <utility>

#include "armplan/solvers/solvers.hpp"
#include "armplan/solution/solution.hpp"
#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/optimizers/chain.hpp"
#include "optimizers/parallel.hpp"
#include "armplan/core/evaluation_log.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "armplan/suite/suite.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"


namespace armplan::python {

namespace py = pybind11;


using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Raised by a solver's Problem when its run has used its budget (the
// PythonSolver catches it and ends the run with the best point seen).
struct PyBudgetExhausted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline py::object json_to_py(const nlohmann::ordered_json& j) {
  // Never destroyed: it must not outlive the interpreter.
  static py::object* loads = new py::object(py::module_::import("json").attr("loads"));
  return (*loads)(j.dump());
}

inline Array to_array(const std::vector<double>& v) {
  Array a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

inline std::vector<double> to_vector(const Array& a, int n, const char* what) {
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(std::string(what) + ": expected a 1-D array of " + std::to_string(n) +
                          " values, got shape (" +
                          [&] {
                            std::string s;
                            for (py::ssize_t k = 0; k < a.ndim(); ++k)
                              s += (k ? ", " : "") + std::to_string(a.shape(k));
                            return s;
                          }() +
                          ")");
  return std::vector<double>(a.data(), a.data() + n);
}

// What a solver's view of the problem knows of its run: the budget, the
// calls used so far, the best point seen by paper fitness.
struct RunView {
  const RunContext* context = nullptr;
  bool alive = true;
  std::vector<double> best_x;
  double best_f = std::numeric_limits<double>::infinity();
  std::vector<double> last_x;  // the last point asked about (smooth-only solvers)
};

// The Python type of BudgetExhausted (set at module import; never freed).
inline py::object* budget_exhausted_type = nullptr;
// The core's last BudgetExhausted raised into Python on this thread.
inline std::exception_ptr& core_refusal() {
  thread_local std::exception_ptr p;
  return p;
}

// armplan.Problem: an owned TrajectoryProblem, or a solver's view of the
// problem of its run (valid during the run only).
class PyProblem {
 public:
  explicit PyProblem(Scenario s)
      : owned_(std::make_shared<TrajectoryProblem>(std::move(s))), p_(owned_.get()) {}
  PyProblem(const Problem* p, std::shared_ptr<RunView> run) : p_(p), run_(std::move(run)) {}
  PyProblem(PyProblem&&) = default;

  const Problem& get() const {
    if (run_ && !run_->alive)
      throw std::runtime_error("this Problem belonged to a solver's run that is over");
    return *p_;
  }
  const TrajectoryProblem& trajectory() const {
    const auto* t = dynamic_cast<const TrajectoryProblem*>(&get());
    if (!t) throw std::runtime_error("not a trajectory problem");
    return *t;
  }
  int dimension() const { return get().dimension(); }
  // x as genes, each a finite number: ValueError naming the first that is not.
  std::vector<double> point(const Array& x) const {
    std::vector<double> v = to_vector(x, dimension(), "x");
    check_finite(v, "x", 0);
    return v;
  }
  void check_finite(const std::vector<double>& v, const std::string& what, size_t row,
                    bool batch = false) const {
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        throw py::value_error(what + (batch ? "[" + std::to_string(row) + "]" : std::string()) +
                              ": gene " + std::to_string(i + 1) + " (" +
                              get().gene_name(static_cast<int>(i)) + ") is " +
                              (std::isnan(v[i]) ? "NaN" : v[i] > 0 ? "inf" : "-inf") +
                              "; every gene must be a finite number");
  }

  // Before a counted call of a solver's run: the budget.
  void before_call(long n = 1) const {
    if (!run_) return;
    const RunContext& c = *run_->context;
    if (c.used() + n > c.budget)
      throw PyBudgetExhausted("the run's budget of " + std::to_string(c.budget) +
                            " problem calls is used up");
  }
  void seen(const std::vector<double>& x, double f) const {
    if (!run_) return;
    run_->last_x = x;
    if (run_->best_x.empty() || f < run_->best_f) {
      run_->best_f = f;
      run_->best_x = x;
    }
  }

  double fitness(const Array& a) const {
    const std::vector<double> x = point(a);
    before_call();
    const double f = get().fitness(x.data());
    seen(x, f);
    return f;
  }
  double penalized(const Array& a) const {
    const std::vector<double> x = point(a);
    before_call();
    double f = 0;
    const double pf = get().penalized_fitness(x.data(), &f);
    seen(x, f);
    return pf;
  }
  Array fitness_batch(const Array& X, int threads, const std::string& kernel) const {
    if (kernel != "exact" && kernel != "simd")
      throw InputError("fitness_batch: kernel '" + kernel + "': expected exact or simd");
    const int n = dimension();
    if (X.ndim() != 2 || X.shape(1) != n)
      throw py::value_error("X: expected a 2-D array of shape (m, " + std::to_string(n) + ")");
    std::vector<std::vector<double>> xs(X.shape(0));
    for (size_t k = 0; k < xs.size(); ++k) {
      xs[k].assign(X.data(k, 0), X.data(k, 0) + n);
      check_finite(xs[k], "X", k, true);
    }
    before_call(static_cast<long>(xs.size()));
    std::vector<double> f;
    {
      py::gil_scoped_release release;
      // Default: all cores; in a solver's run, the run's threads (1 in a bench).
      const int t = threads > 0 ? threads : run_ ? run_->context->threads : hardware_threads();
      f = get().fitness_batch(xs, t, kernel == "simd" ? Problem::BatchKernel::simd
                                                      : Problem::BatchKernel::exact);
    }
    for (size_t k = 0; k < xs.size(); ++k) seen(xs[k], f[k]);
    return to_array(f);
  }
  py::tuple smooth(const Array& a, bool derivatives) const {
    const std::vector<double> x = point(a);
    const Problem& p = get();
    const int n = p.dimension(), m = p.num_constraints();
    before_call();
    double F = 0;
    Array c(m);
    py::object g = py::none(), J = py::none();
    if (derivatives) {
      Array ga(n), Ja(std::vector<py::ssize_t>{m, n});
      p.smooth(x.data(), &F, ga.mutable_data(), c.mutable_data(), Ja.mutable_data());
      g = ga;
      J = Ja;
    } else {
      p.smooth(x.data(), &F, nullptr, c.mutable_data(), nullptr);
    }
    if (run_) run_->last_x = x;
    if (run_ && run_->best_x.empty()) run_->best_x = x;
    return py::make_tuple(F, g, c, J);
  }
  // criteria() and verify() are uncounted (reporting): not for a solver
  // during its run, which would then search on evaluations nobody charged.
  void reporting_only(const char* what) const {
    if (run_)
      throw std::runtime_error(std::string(what) +
                               "() is not available inside a solver's run: it is not counted; "
                               "use fitness(), penalized_fitness() or smooth()");
  }
  py::object criteria(const Array& a) const {
    reporting_only("criteria");
    const std::vector<double> x = point(a);
    return json_to_py(metrics_json(trajectory().criteria(x.data())));
  }
  py::object verify(const Array& a) const {
    reporting_only("verify");
    const std::vector<double> x = point(a);
    return json_to_py(verification_json(trajectory().verify(x.data())));
  }
  py::dict counts() const {
    const EvalCounts c = get().counts();
    py::dict d;
    d["fitness"] = c.fitness;
    d["objective"] = c.objective;
    d["gradient"] = c.gradient;
    d["constraints"] = c.constraints;
    d["jacobian"] = c.jacobian;
    return d;
  }

  // The evaluation log (include/armplan/core/evaluation_log.hpp) over calls the caller
  // makes between start_log() and stop_log().
  void start_log() {
    if (log_) throw std::runtime_error("start_log: a log is already running on this Problem");
    log_ = std::make_unique<EvaluationLog>();
    scope_ = std::make_unique<LogScope>(get(), *log_);
  }
  py::dict stop_log() {
    if (!log_) throw std::runtime_error("stop_log: no log was started (start_log())");
    scope_.reset();
    log_->finalize();
    py::dict d;
    const CallCounts c = log_->counts();
    d["counts"] = calls_dict(c);
    py::list calls;
    for (const LoggedCall& l : log_->calls())
      calls.append(py::make_tuple(to_string(l.kind), l.score.fitness, l.score.feasible));
    d["calls"] = calls;
    py::list history;
    for (const HistoryPoint& h : log_->history()) history.append(history_dict(h));
    d["history"] = history;
    log_.reset();
    return d;
  }

  static py::dict calls_dict(const CallCounts& c) {
    py::dict d;
    d["fitness"] = c.fitness;
    d["penalized"] = c.penalized;
    d["smooth_value"] = c.smooth_value;
    d["smooth_derivatives"] = c.smooth_derivatives;
    d["total"] = c.total();
    return d;
  }
  static py::dict history_dict(const HistoryPoint& h) {
    py::dict d;
    d["evaluations"] = h.evaluations;
    d["best"] = h.best;
    d["feasible"] = h.feasible;
    return d;
  }

  std::shared_ptr<RunView> run() const { return run_; }

 private:
  std::shared_ptr<TrajectoryProblem> owned_;
  const Problem* p_ = nullptr;
  std::shared_ptr<RunView> run_;
  std::unique_ptr<EvaluationLog> log_;
  std::unique_ptr<LogScope> scope_;
};

inline Scenario scenario_of(const py::object& s) {
  if (py::isinstance<py::str>(s)) return resolve_scenario(s.cast<std::string>());
  return s.cast<Scenario>();
}

// The bindings, in the order the module adds them.
void bind_problem(py::module_& m);   // Scenario, Problem
void bind_solvers(py::module_& m);   // Result, solve, bench, register_solver, ...

}  // namespace armplan::python
