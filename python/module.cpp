// armplan._core: the C++ side of the Python module `armplan` (pybind11).
// The package's __init__.py (python/armplan/) re-exports it and adds the
// pure-Python parts (the pagmo protocol, Result helpers).
//
// The one problem definition is the C++ one: Python sees a TrajectoryProblem
// through Problem, every call counted and logged by the problem itself, and
// a Python optimizer runs as a registered Optimizer (PythonSolver below), so
// its runs are measured exactly like the built-in solvers'.
#include "bindings.hpp"

using namespace armplan;
using namespace armplan::python;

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

  bind_problem(m);
  bind_solvers(m);
}
