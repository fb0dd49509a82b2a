// Python optimizers as armplan solvers, armplan.Result, solve, bench and the
// module's functions.
#include "bindings.hpp"

#include <dlfcn.h>
#include <link.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

namespace armplan::python {
namespace {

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
      if (err.matches(PyExc_KeyboardInterrupt) || err.matches(PyExc_SystemExit)) {
        view->alive = false;
        throw;  // the bench stops (completed runs kept), the exception reaches the caller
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
  if (name.empty())
    throw InputError("register_solver: name '': a solver needs a name (it is run as python:NAME)");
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

// The name a callable is registered under: its __name__ ("lambda" for one).
std::string callable_name(const py::object& solver) {
  std::string name = py::hasattr(solver, "__name__") ? py::str(solver.attr("__name__")) : "solver";
  return name == "<lambda>" ? "lambda" : name;
}

// A solver argument: a spec, or a callable (registered under its __name__).
std::string solver_spec(const py::object& solver) {
  if (py::isinstance<py::str>(solver)) return solver.cast<std::string>();
  if (PyCallable_Check(solver.ptr()))
    return register_python(callable_name(solver), solver, false, 16200, "");
  throw py::type_error("solver: a name such as 'ga>ipopt', or a callable fn(problem, budget, seed)");
}

// Two different callables of one name in one bench would share one
// registry entry (the second's): refused, naming them.
void check_distinct_callables(const py::list& solvers) {
  std::map<std::string, py::object> seen;
  for (const py::handle& h : solvers) {
    const py::object s = py::reinterpret_borrow<py::object>(h);
    if (py::isinstance<py::str>(s) || !PyCallable_Check(s.ptr())) continue;
    const std::string name = callable_name(s);
    const auto [it, fresh] = seen.emplace(name, s);
    if (!fresh && !it->second.is(s))
      throw InputError("solvers: two different callables are both named " + quote_value(name) +
                       " (python:" + name + "); give each its own name (def, or "
                       "armplan.register_solver(NAME, fn)) and pass the names");
  }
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
  check_distinct_callables(solvers);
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
  // The bench on a thread of its own; this one (Python's main thread)
  // watches for Ctrl-C (a signal Python only sees between its own steps),
  // and on it asks the bench to take no further run.
  std::atomic<bool> stop{false}, finished{false};
  c.stop = &stop;
  std::exception_ptr error;
  std::optional<py::error_already_set> interrupted;
  {
    py::gil_scoped_release release;
    std::thread bench_thread([&] {
      try {
        std::ostringstream quiet;
        bench::run(c, progress ? static_cast<std::ostream&>(std::cerr) : quiet);
      } catch (...) {
        error = std::current_exception();
      }
      finished = true;
    });
    while (!finished) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (finished || interrupted) continue;
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) {
        interrupted.emplace();  // takes the KeyboardInterrupt Python raised
        stop = true;
      }
    }
    bench_thread.join();
  }
  if (interrupted) throw std::move(*interrupted);
  if (error) std::rethrow_exception(error);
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

void bind_solvers(py::module_& m) {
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

}  // namespace armplan::python
