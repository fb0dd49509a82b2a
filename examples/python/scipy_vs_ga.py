"""scipy's differential evolution and SLSQP beside the paper's GA and
armplan's ga>ipopt, on the paper's two case studies, measured by armplan's
bench: every call counted by the problem, every answer verified on the dense
grid, COCO's targets and aRT.

    export PYTHONPATH=$PWD/build/python
    python3 examples/python/scipy_vs_ga.py --seeds 5 --out out/scipy

- python:de      scipy.optimize.differential_evolution on the penalized
                 fitness (finite everywhere), its generations sized to the
                 budget; it stops at the budget if not before.
- python:slsqp   scipy.optimize.minimize(method="SLSQP") on the smooth form
                 with armplan's exact gradient and constraint Jacobian (one
                 smooth call gives value, gradient, constraints and Jacobian:
                 they are cached per point), from a random start.
- ga>python:slsqp  the same SLSQP polishing the GA's best (a local stage).
"""
import argparse
import warnings

import armplan  # first: it loads the LAPACK and BLAS that keep Ipopt's runs reproducible

import numpy as np
from scipy.optimize import differential_evolution, minimize


def de(problem, budget, seed):
    lo, hi = problem.bounds
    popsize = 15                                   # scipy's default: 15 x dimension points
    per_generation = popsize * problem.dimension
    result = differential_evolution(
        problem.penalized_fitness, list(zip(lo, hi)), popsize=popsize, seed=seed,
        maxiter=max(1, budget // per_generation - 1), tol=0, polish=False, init="sobol")
    return result.x


class SmoothCache:
    """One smooth-form call per point for SLSQP's fun, jac and constraints."""

    def __init__(self, problem):
        self.problem, self.key, self.value = problem, None, None

    def at(self, x):
        k = x.tobytes()
        if k != self.key:
            self.key, self.value = k, self.problem.smooth(x)
        return self.value


def slsqp(problem, budget, seed):
    lo, hi = problem.bounds
    x0 = problem.x0
    if x0 is None:
        x0 = np.random.default_rng(seed).uniform(lo, hi)
    s = SmoothCache(problem)
    best = [x0]

    def remember(xk):
        best[0] = np.clip(xk, lo, hi)

    cons = {"type": "ineq",                        # scipy: fun(x) >= 0; armplan: c(x) <= 0
            "fun": lambda x: -s.at(x)[2], "jac": lambda x: -s.at(x)[3]}
    try:
        r = minimize(lambda x: s.at(x)[0], x0, jac=lambda x: s.at(x)[1], method="SLSQP",
                     bounds=list(zip(lo, hi)), constraints=[cons], callback=remember,
                     options={"maxiter": 200, "ftol": 1e-10})
        return np.clip(r.x, lo, hi)
    except armplan.BudgetExhausted:                # the last iterate it reached
        return best[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--budget", type=int, default=16200)
    ap.add_argument("--out", default="out/scipy-vs-ga")
    a = ap.parse_args()
    # SLSQP steps a hair past the bounds and clips (harmless): say it once, not per run.
    warnings.filterwarnings("ignore", message="Values in x were outside bounds")
    armplan.register_solver("de", de, description="scipy differential_evolution")
    armplan.register_solver("slsqp", slsqp, local=True, default_budget=2000,
                            description="scipy SLSQP with armplan's exact derivatives")
    solvers = ["ga", "ga>ipopt", "python:de", "python:slsqp", "ga>python:slsqp"]
    summary = armplan.bench(scenarios=["paper-free", "paper-obstacle"], solvers=solvers,
                            seeds=a.seeds, budget=a.budget, out=a.out, resume=True)
    print("%d seeds, budget %d calls per run (bench folder: %s)\n" % (a.seeds, a.budget, a.out))
    print("| scenario | solver | feasible | best f | median f | succ 1% | aRT 1% (evals) | median time (s) |")
    print("|---|---|---|---|---|---|---|---|")
    k = summary["targets_eps"].index(0.01)
    for sc in summary["scenarios"]:
        for s in sc["solvers"]:
            art = s["aRT"][k]
            print("| %s | %s | %d/%d | %.4f | %.4f | %d/%d | %s | %.3f |" % (
                sc["scenario"], s["solver"], s["feasible"], s["runs"], s["best"], s["median"],
                s["successes"][k], s["runs"], "inf" if art is None else "%.0f" % art,
                s["median_time_s"]))
        print("|  | f_ref = %.4f (%s) |  |  |  |  |  |  |" % (sc["f_ref"], sc["f_ref_from"]))


if __name__ == "__main__":
    main()
