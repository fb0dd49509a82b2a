"""armplan from Python: the paper's trajectory problem, armplan's solvers and
benches, and your own optimizer measured beside them.

    import armplan
    s = armplan.Scenario.load("paper-free")
    p = armplan.Problem(s)
    lo, hi = p.bounds
    f = p.fitness((lo + hi) / 2)
    r = armplan.solve(s, solver="ga>ipopt", seed=1)
    r.f, r.x, r.verification

A Python optimizer is a callable ``fn(problem, budget, seed) -> x``; pass it
as ``solver=`` to ``solve`` or in ``solvers=[...]`` of ``bench``, or register
it (``register_solver("de", fn, local=False)``) and use ``"python:de"`` in a
chain such as ``"ga>python:de"``. Its problem counts and logs every call
itself; at the budget a call raises ``BudgetExhausted`` (the run then ends
with the best point the problem saw). docs/extending.md says more.
"""
from ._core import (BudgetExhausted, InputError, Problem, Result, Scenario, backends,
                    builtin_scenarios, register_solver, solvers, suite)
from ._core import bench as _bench
from ._core import solve as _solve
from .pagmo import PagmoProblem

__all__ = ["BudgetExhausted", "InputError", "PagmoProblem", "Problem", "Result", "Scenario",
           "backends", "bench", "builtin_scenarios", "register_solver", "solve", "solvers",
           "suite"]


def solve(scenario, solver="ga>ipopt", seed=1, budget=None, params=None, threads=1,
          polish_top=1, out=None):
    """One run: `scenario` a Scenario or a name/path, `solver` a spec
    ("ga", "ga>ipopt", "nlopt:LN_COBYLA") or a callable fn(problem, budget,
    seed) -> x. Returns a Result (x, f, status, stages, history,
    verification, metrics, solution); `out` writes solution.json and
    trajectory.csv there, as `armplan solve --out` does."""
    return _solve(scenario, solver, seed, budget, dict(params or {}), threads, polish_top, out)


def bench(scenarios=("paper-free", "paper-obstacle"), solvers=("ga", "ga>ipopt"), seeds=15,
          budget=16200, out=None, resume=False, jobs=0, polish_top=1, references=None,
          progress=False):
    """A bench as `armplan bench` runs it (runs.jsonl, summary.md/.json,
    ecdf.csv, ... in `out`): `solvers` may mix specs and Python callables.
    Returns summary.json as a dict. Python solvers run one at a time, in
    this process, beside the thread-safe built-in runs."""
    if out is None:
        raise InputError("bench: out= (an output folder) is required")
    return _bench(list(scenarios), list(solvers), seeds, budget, str(out), resume, jobs,
                  polish_top, references or "", progress)
