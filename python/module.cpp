// armplan._core: the C++ side of the Python module `armplan` (pybind11).
// The package's __init__.py (python/armplan/) re-exports it and adds the
// pure-Python parts (the pagmo protocol, Result helpers).
//
// The one problem definition is the C++ one: Python sees a TrajectoryProblem
// through Problem, every call counted and logged by the problem itself, and
// a Python optimizer runs as a registered Optimizer (PythonSolver below), so
// its runs are measured exactly like the built-in solvers'.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <dlfcn.h>
#include <link.h>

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

namespace py = pybind11;
using namespace armplan;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Raised by a solver's Problem when its run has used its budget (the
// PythonSolver catches it and ends the run with the best point seen).
struct PyBudgetExhausted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

py::object json_to_py(const nlohmann::ordered_json& j) {
  // Never destroyed: it must not outlive the interpreter.
  static py::object* loads = new py::object(py::module_::import("json").attr("loads"));
  return (*loads)(j.dump());
}

Array to_array(const std::vector<double>& v) {
  Array a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

std::vector<double> to_vector(const Array& a, int n, const char* what) {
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
py::object* budget_exhausted_type = nullptr;
// The core's last BudgetExhausted raised into Python on this thread.
std::exception_ptr& core_refusal() {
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
  std::vector<double> point(const Array& x) const { return to_vector(x, dimension(), "x"); }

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
    for (size_t k = 0; k < xs.size(); ++k) xs[k].assign(X.data(k, 0), X.data(k, 0) + n);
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

// ---- Python optimizers as solvers ------------------------------------------

struct PythonEntry {
  py::object function;
  bool local = false;
  long default_budget = 16200;
};
// Never destroyed: the registry outlives the interpreter.
std::mutex& entries_mutex() {
  static auto* m = new std::mutex;
  return *m;
}
std::map<std::string, PythonEntry>& entries() {
  static auto* e = new std::map<std::string, PythonEntry>;
  return *e;
}

std::string python_message(py::error_already_set& e) {
  std::string type = "Exception";
  try {
    type = py::str(e.type().attr("__name__"));
  } catch (...) {
  }
  return type + ": " + e.value().attr("__str__")().cast<std::string>();
}

// A registered Python callable `fn(problem, budget, seed) -> x`. Runs one at
// a time in a process (it needs the interpreter's lock): ThreadSafety::none,
// so a bench runs it in this process between its thread-safe runs; and not
// portable: never in a worker process (one has no interpreter, nor fn).
class PythonSolver final : public Optimizer {
 public:
  // Made where the solver is looked up (perhaps on a thread without the
  // interpreter's lock): copies what it needs but the callable, which run()
  // takes under the lock.
  explicit PythonSolver(std::string key) : key_(std::move(key)) {
    std::lock_guard lock(entries_mutex());
    const PythonEntry& e = entries().at(key_);
    local_ = e.local;
    default_budget_ = e.default_budget;
  }
  std::string name() const override { return key_; }
  long default_budget(const Problem&) const override { return default_budget_; }
  bool is_local() const override { return local_; }
  bool portable() const override { return false; }  // a worker process has no interpreter
  ThreadSafety thread_safety() const override { return ThreadSafety::none; }

 protected:
  Outcome run(const Problem& problem, const RunContext& ctx) const override {
    py::gil_scoped_acquire gil;
    py::object function;
    {
      std::lock_guard lock(entries_mutex());
      function = entries().at(key_).function;
    }
    auto view = std::make_shared<RunView>();
    view->context = &ctx;
    Outcome out;
    py::object x;
    core_refusal() = nullptr;
    try {
      py::object p = py::cast(PyProblem(&problem, view));
      x = function(p, ctx.budget, ctx.seed);
      out.status = ctx.used() >= ctx.budget ? Status::budget_exhausted : Status::converged;
      out.message = "the Python solver returned";
    } catch (py::error_already_set& err) {
      if (std::exception_ptr refusal = std::exchange(core_refusal(), nullptr)) {
        view->alive = false;
        std::rethrow_exception(refusal);  // the run whose budget it is stops
      }
      if (err.matches(*budget_exhausted_type)) {
        out.status = Status::budget_exhausted;
        out.message = "budget used up; the best point the problem saw";
      } else {
        out.status = Status::failed;
        out.message = "Python: " + python_message(err);
      }
      x = py::none();
    }
    view->alive = false;
    if (!x.is_none()) {
      try {
        const Array a = x.cast<Array>();
        std::vector<double> v = to_vector(a, problem.dimension(), "the returned x");
        const std::vector<std::string> bad = bounds_violations(problem, v);
        if (!bad.empty()) throw py::value_error("the returned x: " + bad.front());
        out.x = std::move(v);
      } catch (py::error_already_set& err) {
        out.status = Status::failed;
        out.message = "Python: " + python_message(err);
      } catch (const std::exception& err) {
        out.status = Status::failed;
        out.message = std::string("Python: ") + err.what();
      }
    }
    if (out.x.empty()) out.x = fallback(problem, ctx, *view);
    return out;
  }

 private:
  // No usable answer: the best point the problem saw, else the start point,
  // else the middle of the box.
  static std::vector<double> fallback(const Problem& p, const RunContext& ctx, const RunView& v) {
    if (!v.best_x.empty()) return v.best_x;
    if (ctx.x0) return *ctx.x0;
    std::vector<double> mid(p.dimension());
    for (int i = 0; i < p.dimension(); ++i) mid[i] = 0.5 * (p.lower()[i] + p.upper()[i]);
    return mid;
  }
  std::string key_;
  bool local_ = false;
  long default_budget_ = 0;
};

std::string register_python(const std::string& name, py::object fn, bool local, long budget,
                            const std::string& description) {
  if (!PyCallable_Check(fn.ptr())) throw py::type_error("register_solver: fn is not callable");
  if (budget < 1) throw InputError("register_solver: default_budget must be >= 1, got " +
                                   std::to_string(budget));
  const std::string key = "python:" + name;
  {
    std::lock_guard lock(entries_mutex());
    entries()[key] = {fn, local, budget};
  }
  register_solver(
      key, description.empty() ? "a Python optimizer" : description,
      [key](const std::string&) { return std::make_unique<PythonSolver>(key); }, {key},
      /*replace=*/true);
  return key;
}

// A solver argument: a spec, or a callable (registered under its __name__).
std::string solver_spec(const py::object& solver) {
  if (py::isinstance<py::str>(solver)) return solver.cast<std::string>();
  if (PyCallable_Check(solver.ptr())) {
    std::string name = py::hasattr(solver, "__name__") ? py::str(solver.attr("__name__")) : "solver";
    if (name == "<lambda>") name = "lambda";
    return register_python(name, solver, false, 16200, "");
  }
  throw py::type_error("solver: a name such as 'ga>ipopt', or a callable fn(problem, budget, seed)");
}

Scenario scenario_of(const py::object& s) {
  if (py::isinstance<py::str>(s)) return resolve_scenario(s.cast<std::string>());
  return s.cast<Scenario>();
}

std::map<std::string, std::string> params_of(const py::dict& d) {
  std::map<std::string, std::string> out;
  for (auto [k, v] : d) out[py::str(k)] = py::str(v);
  return out;
}

// armplan.Result: a run's result and its solution.json.
struct PyResult {
  Result r;
  std::shared_ptr<TrajectoryProblem> problem;
  std::string scenario_arg, solver;
  std::uint64_t seed = 1;
  nlohmann::ordered_json solution;

  void write(const std::string& dir) const {
    OutputDir out(dir);
    out.stage("solution.json", solution.dump(2) + "\n");
    out.stage("trajectory.csv", trajectory_csv(*problem, r.x));
    out.commit();
  }
};

PyResult solve(const py::object& scenario, const py::object& solver, std::uint64_t seed,
               std::optional<long> budget, const py::dict& params, int threads, int polish_top,
               std::optional<std::string> out) {
  PyResult res;
  Scenario s = scenario_of(scenario);
  res.scenario_arg = py::isinstance<py::str>(scenario) ? scenario.cast<std::string>() : s.name;
  res.solver = solver_spec(solver);
  res.seed = seed;
  const auto opt = make_solver(default_registry(), res.solver, params_of(params));
  res.problem = std::make_shared<TrajectoryProblem>(std::move(s));
  opt->check_problem(*res.problem);
  RunOptions o;
  o.seed = seed;
  o.budget = budget.value_or(0);
  o.threads = threads > 0 ? threads : hardware_threads();
  o.polish_top = polish_top;
  {
    py::gil_scoped_release release;
    res.r = opt->minimize(*res.problem, o);
  }
  res.solution = solution_json(*res.problem, res.scenario_arg, res.solver, seed, res.r);
  if (out) res.write(*out);
  return res;
}

py::object run_bench(const std::vector<std::string>& scenarios, const py::list& solvers, int seeds,
                 long budget, const std::string& out, bool resume, int jobs, int polish_top,
                 const std::string& references, bool progress, const std::string& worker) {
  bench::Config c;
  c.scenarios = scenarios;
  for (const py::handle& s : solvers) c.solvers.push_back(solver_spec(py::reinterpret_borrow<py::object>(s)));
  c.seeds = seeds;
  c.budget = budget;
  c.out = out;
  c.resume = resume;
  c.jobs = jobs;
  c.polish_top = polish_top;
  c.references = references;
  c.worker = worker;
  {
    py::gil_scoped_release release;
    std::ostringstream quiet;
    bench::run(c, progress ? static_cast<std::ostream&>(std::cerr) : quiet);
  }
  std::ifstream in(out + "/summary.json");
  std::stringstream text;
  text << in.rdbuf();
  return py::module_::import("json").attr("loads")(text.str());
}

// The file of the library of this soname (liblapack.so.3, libblas.so.3)
// that this process loaded (a library that needs that soname gets the one
// loaded first); empty if none is.
std::string loaded_library(const std::string& soname) {
  void* h = dlopen(soname.c_str(), RTLD_LAZY | RTLD_NOLOAD);
  if (!h) return "";
  const link_map* map = nullptr;
  std::string path;
  if (dlinfo(h, RTLD_DI_LINKMAP, &map) == 0 && map && map->l_name) path = map->l_name;
  dlclose(h);
  return path;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "armplan's C++ core: scenarios, the problem, solvers, benches";
  // The CLI's message, as a ValueError subclass.
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  budget_exhausted_type = new py::object(
      py::register_exception<PyBudgetExhausted>(m, "BudgetExhausted", PyExc_RuntimeError));
  // The core's refusal of a call past an enclosing run's budget (a chain's,
  // the hybrid's): raised in Python as the same type, and kept so that the
  // Python solver's caller rethrows it to the run it belongs to.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const armplan::BudgetExhausted& e) {
      core_refusal() = p;
      PyErr_SetString(budget_exhausted_type->ptr(), e.what());
    }
  });

  py::class_<Scenario>(m, "Scenario")
      .def_static("load", &resolve_scenario, py::arg("name_or_path"),
                  "A built-in name ('paper-free'), a suite instance ('obstacles/k2/3') or a YAML file")
      .def_static("from_yaml", &parse_scenario_yaml, py::arg("text"), py::arg("where") = "<string>")
      .def("to_yaml", &scenario_to_yaml)
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_property_readonly("links", [](const Scenario& s) { return s.robot.dof(); })
      .def_property_readonly("lengths", [](const Scenario& s) { return s.robot.lengths; })
      .def_property_readonly("masses", [](const Scenario& s) { return s.robot.masses; })
      .def_property_readonly("torque_limits", [](const Scenario& s) { return s.robot.torque_limits; })
      .def_property_readonly("gravity", [](const Scenario& s) { return s.robot.gravity; })
      .def_readonly("start_joints", &Scenario::start_joints)
      .def_property_readonly("goal", [](const Scenario& s) { return py::make_tuple(s.goal_x, s.goal_y); })
      .def_readonly("via_points", &Scenario::via_points)
      .def_property_readonly("obstacles",
                             [](const Scenario& s) {
                               py::list l;
                               for (const Circle& c : s.obstacles) l.append(py::make_tuple(c.x, c.y, c.radius));
                               return l;
                             })
      .def_property_readonly("weights",
                             [](const Scenario& s) {
                               return py::make_tuple(s.weights[0], s.weights[1], s.weights[2], s.weights[3]);
                             })
      .def_readonly("samples_per_segment", &Scenario::samples_per_segment)
      .def_readonly("verify_samples_per_segment", &Scenario::verify_samples_per_segment)
      .def_readonly("torque_tolerance", &Scenario::torque_tolerance)
      .def_readonly("clearance_tolerance", &Scenario::clearance_tolerance)
      .def_readonly("clearance_margin", &Scenario::clearance_margin)
      .def_readonly("torque_margin", &Scenario::torque_margin)
      .def_readonly("smoothing", &Scenario::smoothing)
      .def_readonly("exchange_rounds", &Scenario::exchange_rounds)
      .def_property_readonly("gene_names", &gene_names)
      .def("__repr__", [](const Scenario& s) { return "<armplan.Scenario '" + s.name + "'>"; });

  py::class_<PyProblem>(m, "Problem")
      .def(py::init([](const py::object& s) { return PyProblem(scenario_of(s)); }), py::arg("scenario"))
      .def_property_readonly("name", [](const PyProblem& p) { return p.get().name(); })
      .def_property_readonly("dimension", &PyProblem::dimension)
      .def_property_readonly("num_constraints", [](const PyProblem& p) { return p.get().num_constraints(); })
      .def_property_readonly("bounds",
                             [](const PyProblem& p) {
                               return py::make_tuple(to_array(p.get().lower()), to_array(p.get().upper()));
                             })
      .def_property_readonly("gene_names",
                             [](const PyProblem& p) {
                               std::vector<std::string> g;
                               for (int i = 0; i < p.dimension(); ++i) g.push_back(p.get().gene_name(i));
                               return g;
                             })
      .def_property_readonly("scenario", [](const PyProblem& p) { return p.trajectory().scenario(); })
      .def_property_readonly("budget",
                             [](const PyProblem& p) -> py::object {
                               if (!p.run()) return py::none();
                               return py::int_(p.run()->context->budget);
                             })
      .def_property_readonly("x0",
                             [](const PyProblem& p) -> py::object {
                               if (!p.run() || !p.run()->context->x0) return py::none();
                               return to_array(*p.run()->context->x0);
                             })
      .def_property_readonly("used",
                             [](const PyProblem& p) -> py::object {
                               if (!p.run()) return py::none();
                               p.get();
                               return py::int_(p.run()->context->used());
                             })
      .def("fitness", &PyProblem::fitness, py::arg("x"))
      .def("penalized_fitness", &PyProblem::penalized, py::arg("x"))
      .def("fitness_batch", &PyProblem::fitness_batch, py::arg("X"), py::arg("threads") = 0,
           py::arg("kernel") = "exact")
      .def("smooth", &PyProblem::smooth, py::arg("x"), py::arg("derivatives") = true)
      .def("criteria", &PyProblem::criteria, py::arg("x"))
      .def("verify", &PyProblem::verify, py::arg("x"))
      .def("acceptable",
           [](const PyProblem& p, const Array& a) {
             const std::vector<double> x = p.point(a);
             return p.get().acceptable(x.data());
           })
      .def("within_limits",
           [](const PyProblem& p, const Array& a, double max_alpha) -> py::object {
             const std::vector<double> x = p.point(a);
             if (!(max_alpha >= 1 && std::isfinite(max_alpha)))
               throw InputError("within_limits: max_alpha must be a finite number >= 1, got " +
                                std::to_string(max_alpha));
             const Problem::Retimed r = p.get().within_limits(x.data(), max_alpha);
             if (r.x.empty()) return py::none();
             return py::make_tuple(to_array(r.x), r.alpha);
           },
           py::arg("x"), py::arg("max_alpha") = 1.01)
      .def("time_scaled",
           [](const PyProblem& p, const Array& a, double alpha) -> py::object {
             const std::vector<double> x = p.point(a);
             if (!(alpha > 0 && std::isfinite(alpha)))
               throw InputError("time_scaled: alpha must be a finite number > 0, got " +
                                std::to_string(alpha));
             const std::vector<double> y = p.trajectory().time_scaled(x.data(), alpha);
             if (y.empty()) return py::none();
             return to_array(y);
           },
           py::arg("x"), py::arg("alpha"))
      .def_property_readonly("counts", &PyProblem::counts)
      .def("start_log", &PyProblem::start_log)
      .def("stop_log", &PyProblem::stop_log);

  py::class_<PyResult>(m, "Result")
      .def_property_readonly("x", [](const PyResult& r) { return to_array(r.r.x); })
      .def_property_readonly("f", [](const PyResult& r) { return r.r.f; })
      .def_property_readonly("status", [](const PyResult& r) { return std::string(to_string(r.r.status)); })
      .def_property_readonly("message", [](const PyResult& r) { return r.r.message; })
      .def_property_readonly("solver", [](const PyResult& r) { return r.solver; })
      .def_property_readonly("seed", [](const PyResult& r) { return r.seed; })
      .def_property_readonly("budget", [](const PyResult& r) { return r.r.budget; })
      .def_property_readonly("calls", [](const PyResult& r) { return PyProblem::calls_dict(r.r.calls); })
      .def_property_readonly("evaluations", [](const PyResult& r) { return r.r.calls.total(); })
      .def_property_readonly("wall_time_s", [](const PyResult& r) { return r.r.wall_time_s; })
      .def_property_readonly("cpu_time_s", [](const PyResult& r) { return r.r.cpu_time_s; })
      .def_property_readonly("history",
                             [](const PyResult& r) {
                               py::list l;
                               for (const HistoryPoint& h : r.r.history) l.append(PyProblem::history_dict(h));
                               return l;
                             })
      .def_property_readonly("stages", [](const PyResult& r) { return json_to_py(r.solution.value("stages", nlohmann::ordered_json::array())); })
      .def_property_readonly("metrics", [](const PyResult& r) { return json_to_py(r.solution["metrics"]); })
      .def_property_readonly("verification", [](const PyResult& r) { return json_to_py(r.solution["verification"]); })
      .def_property_readonly("solution", [](const PyResult& r) { return json_to_py(r.solution); })
      .def("write", &PyResult::write, py::arg("out"),
           "Writes solution.json and trajectory.csv to the folder `out` (as `armplan solve --out`)")
      .def("__repr__", [](const PyResult& r) {
        std::ostringstream s;
        s << "<armplan.Result " << r.solver << " seed " << r.seed << ": f " << r.r.f << ", "
          << to_string(r.r.status) << ">";
        return s.str();
      });

  m.def("solve", &solve, py::arg("scenario"), py::arg("solver") = "ga>ipopt", py::arg("seed") = 1,
        py::arg("budget") = py::none(), py::arg("params") = py::dict(), py::arg("threads") = 1,
        py::arg("polish_top") = 1, py::arg("out") = py::none());
  m.def("bench", &run_bench, py::arg("scenarios"), py::arg("solvers"), py::arg("seeds") = 15,
        py::arg("budget") = 16200, py::arg("out"), py::arg("resume") = false, py::arg("jobs") = 0,
        py::arg("polish_top") = 1, py::arg("references") = "", py::arg("progress") = false,
        py::arg("worker") = "");
  m.def("register_solver", &register_python, py::arg("name"), py::arg("fn"), py::arg("local") = false,
        py::arg("default_budget") = 16200, py::arg("description") = "");
  m.def("solvers", [] {
    std::vector<std::string> out;
    for (const auto& l : default_registry().list()) out.push_back(l.name);
    return out;
  });
  m.def("backends", &built_backends);
  m.def("_loaded_library", &loaded_library, py::arg("soname"));
  // soname -> the folder of the reference library the build links first
  // (ARMPLAN_REFERENCE_BLAS_LAPACK); empty without it.
  std::map<std::string, std::string> reference;
#ifdef ARMPLAN_REFERENCE_LAPACK_DIR
  reference["liblapack.so.3"] = ARMPLAN_REFERENCE_LAPACK_DIR;
  reference["libblas.so.3"] = ARMPLAN_REFERENCE_BLAS_DIR;
#endif
  m.attr("_reference_libraries") = reference;
  m.def("builtin_scenarios", &builtin_scenarios);
  m.def("suite", [](const std::string& name) {
    std::vector<std::string> ids;
    for (const SuiteEntry& e : suite_entries(name)) ids.push_back(e.id);
    return ids;
  }, py::arg("name") = "armplan-v1");
}
