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

import os as _os
import warnings as _warnings

from ._core import _loaded_library, _reference_libraries


def _check_blas_lapack():
    """Warns when Ipopt's runs will not be reproducible: the build asked for
    Debian's reference LAPACK and BLAS (ARMPLAN_REFERENCE_BLAS_LAPACK) but
    this process had loaded another liblapack.so.3 or libblas.so.3 before
    armplan (numpy or scipy imported first load the system's alternatives,
    e.g. ATLAS's, with which one seed gave two different Ipopt runs). Import
    armplan first to avoid it."""
    for soname, folder in sorted(_reference_libraries.items()):
        loaded = _loaded_library(soname)
        where = _os.path.realpath(loaded) if loaded else ""
        if where and _os.path.dirname(where) != folder:
            _warnings.warn(
                f"armplan: this process uses the {soname} in {where}, "
                f"loaded before armplan, not the reference one in {folder}: Ipopt's polish "
                "(ipopt, ga>ipopt, hybrid) may give different results from the same seed; "
                "import armplan before numpy and scipy", RuntimeWarning, stacklevel=3)


_check_blas_lapack()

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


def _armplan_command():
    """The armplan command of this module's build or install: build/bin/armplan
    beside build/python/armplan, or P/bin/armplan beside
    P/lib/python3/dist-packages/armplan; ARMPLAN_EXE overrides."""
    if _os.environ.get("ARMPLAN_EXE"):
        return _os.environ["ARMPLAN_EXE"]
    here = _os.path.dirname(_os.path.abspath(__file__))
    for up in (2, 4):
        root = here
        for _ in range(up):
            root = _os.path.dirname(root)
        exe = _os.path.join(root, "bin", "armplan")
        if _os.access(exe, _os.X_OK):
            return exe
    return ""


def bench(scenarios=("paper-free", "paper-obstacle"), solvers=("ga", "ga>ipopt"), seeds=15,
          budget=16200, out=None, resume=False, jobs=0, polish_top=1, references=None,
          progress=False, worker="auto"):
    """A bench as `armplan bench` runs it (runs.jsonl, summary.md/.json,
    ecdf.csv, ... in `out`): `solvers` may mix specs and Python callables.
    Returns summary.json as a dict. Python solvers run one at a time, in
    this process, beside the other runs; the built-in solvers that must run
    one at a time in a process (Ipopt) run in worker processes of the
    armplan command (`worker`: its path; "auto" finds the one of this
    build or install; None: none, they then run one at a time here)."""
    if out is None:
        raise InputError("bench: out= (an output folder) is required")
    if worker == "auto":
        worker = _armplan_command()
    return _bench(list(scenarios), list(solvers), seeds, budget, str(out), resume, jobs,
                  polish_top, references or "", progress, worker or "")
