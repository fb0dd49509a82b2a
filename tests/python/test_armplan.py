"""The Python module against independent oracles: the armplan command's own
files (the C++ results of the same run), central finite differences, hand
counts of the calls a solver makes, and the CLI's error messages.
Run by ctest (tests/CMakeLists.txt) with PYTHONPATH=build/python and
ARMPLAN_EXE=build/bin/armplan."""
import json
import os
import subprocess
import sys

# armplan before numpy: its reference LAPACK and BLAS are then the ones this
# process loads (armplan/__init__.py, _check_blas_lapack), so in-process runs
# are the armplan command's, bit for bit.
import armplan  # noqa: I001

import numpy as np
import pytest

EXE = os.environ["ARMPLAN_EXE"]


def cli(*args):
    return subprocess.run([EXE, *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def cli_ga(tmp_path_factory):
    """`armplan solve` of paper-obstacle, ga, seed 7: the C++ result."""
    out = tmp_path_factory.mktemp("cli") / "ga"
    r = cli("solve", "--scenario", "paper-obstacle", "--solver", "ga", "--seed", "7",
            "--threads", "1", "--out", str(out))
    assert r.returncode == 0, r.stderr
    return json.loads((out / "solution.json").read_text())


def test_scenario_fields_and_yaml_round_trip():
    s = armplan.Scenario.load("paper-obstacle")
    assert s.links == 3 and s.via_points == 1
    assert s.weights == (1.0, 2.0, 2.0, 1.0)            # the paper's eq. 26
    assert s.obstacles == [(-0.5, 1.8, 0.35)]           # formulation.md, the paper's obstacle
    assert s.gene_names == ["q1", "q2", "q3", "qg", "qd1", "qd2", "qd3", "t1", "t2"]
    t = armplan.Scenario.from_yaml(s.to_yaml())
    x = (np.array(armplan.Problem(s).bounds[0]) + armplan.Problem(s).bounds[1]) / 2
    x[-2:] = 1.2
    assert armplan.Problem(t).fitness(x) == armplan.Problem(s).fitness(x)


def test_bad_scenario_raises_the_clis_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nrobot:\n  links: 0\n")
    r = cli("solve", "--scenario", str(bad), "--solver", "ga", "--out", str(tmp_path / "o"))
    assert r.returncode == 2
    with pytest.raises(armplan.InputError) as e:
        armplan.Scenario.load(str(bad))
    assert str(e.value) in r.stderr                     # the same one line
    with pytest.raises(ValueError):                     # InputError is a ValueError
        armplan.Scenario.from_yaml("name: x\nfoo: 1\n")


def test_fitness_equals_the_cli_to_the_last_bit(cli_ga):
    p = armplan.Problem("paper-obstacle")
    x = np.array(cli_ga["x"])
    assert p.fitness(x) == cli_ga["metrics"]["fitness"]
    crit = p.criteria(x)
    assert crit == cli_ga["metrics"]                    # every key and value
    assert p.verify(x) == cli_ga["verification"]
    X = np.stack([x, x * 0.999, x])
    f = p.fitness_batch(X, threads=2)
    assert f[0] == f[2] == cli_ga["metrics"]["fitness"]
    assert f[1] == p.fitness(X[1])
    fs = p.fitness_batch(X, kernel="simd")             # SIMD lanes: equal to 1e-12
    np.testing.assert_allclose(fs, f, rtol=1e-12)


def test_solve_reproduces_the_cli_run(cli_ga, tmp_path):
    r = armplan.solve("paper-obstacle", solver="ga", seed=7, out=str(tmp_path / "py"))
    assert r.x.tolist() == cli_ga["x"]                  # same run, bit for bit
    assert r.f == cli_ga["metrics"]["fitness"]
    assert {k: r.calls[k] for k in cli_ga["calls"]} == cli_ga["calls"]
    assert r.verification == cli_ga["verification"]
    v = cli("verify", str(tmp_path / "py" / "solution.json"))
    assert v.returncode == 0, v.stdout + v.stderr       # the CLI accepts what Python wrote


def test_smooth_form_against_the_cli_and_finite_differences(cli_ga):
    p = armplan.Problem("paper-obstacle")
    x = np.array(cli_ga["x"])
    F, g, c, J = p.smooth(x)
    worst = cli_ga["smooth_form"]["worst_constraint"]
    assert abs(c.max() - worst["value"]) <= 1e-12 * max(1.0, abs(worst["value"]))
    h = 1e-6
    for i in range(p.dimension):
        e = np.zeros(p.dimension)
        e[i] = h
        Fp, _, cp, _ = p.smooth(x + e, derivatives=False)
        Fm, _, cm, _ = p.smooth(x - e, derivatives=False)
        assert abs((Fp - Fm) / (2 * h) - g[i]) <= 1e-5 * max(1.0, abs(g[i]))
        np.testing.assert_allclose((cp - cm) / (2 * h), J[:, i], rtol=1e-4, atol=1e-5)
    # The value-only pass (doubles) and the derivative pass (Jets) round
    # differently in the last bits.
    F2, g2, c2, J2 = p.smooth(x, derivatives=False)
    assert g2 is None and J2 is None
    assert abs(F2 - F) <= 1e-12 * abs(F)
    np.testing.assert_allclose(c2, c, rtol=1e-12, atol=1e-12)


def test_counts_and_evaluation_log():
    p = armplan.Problem("paper-free")
    lo, hi = p.bounds
    x = (lo + hi) / 2
    p.start_log()
    p.fitness(x)
    p.fitness_batch(np.stack([x, x, x]))
    p.smooth(x)
    p.smooth(x, derivatives=False)
    log = p.stop_log()
    assert log["counts"] == {"fitness": 4, "penalized": 0, "smooth_value": 1,
                             "smooth_derivatives": 1, "total": 6}
    assert [k for k, _, _ in log["calls"]] == ["fitness"] * 4 + ["smooth_derivatives", "smooth_value"]
    assert p.counts == {"fitness": 4, "objective": 2, "gradient": 1, "constraints": 2, "jacobian": 1}


def random_search(problem, budget, seed):
    """Exactly `budget` calls: budget - 10 in one batch, then 10 single ones."""
    rng = np.random.default_rng(seed)
    lo, hi = problem.bounds
    X = rng.uniform(lo, hi, size=(budget - 10, problem.dimension))
    f = list(problem.fitness_batch(X))
    for _ in range(10):
        x = rng.uniform(lo, hi)
        X = np.vstack([X, x])
        f.append(problem.fitness(x))
    return X[int(np.argmin(f))]


def test_python_solver_counted_exactly_and_reproducible():
    a = armplan.solve("paper-free", solver=random_search, seed=5, budget=700)
    b = armplan.solve("paper-free", solver=random_search, seed=5, budget=700)
    c = armplan.solve("paper-free", solver=random_search, seed=6, budget=700)
    assert a.solver == "python:random_search"
    assert a.calls == {"fitness": 700, "penalized": 0, "smooth_value": 0,
                       "smooth_derivatives": 0, "total": 700}
    assert a.x.tolist() == b.x.tolist() and a.f == b.f and a.history == b.history
    assert c.x.tolist() != a.x.tolist()
    # The reported f is the paper fitness of the returned x (scored by armplan).
    assert a.f == armplan.Problem("paper-free").fitness(a.x)


def test_budget_is_enforced_by_the_problem(cli_ga):
    x = np.array(cli_ga["x"])
    def greedy(problem, budget, seed):
        while True:                                      # never stops by itself
            problem.fitness(x)
    r = armplan.solve("paper-obstacle", solver=greedy, seed=1, budget=123)
    assert r.status == "budget_exhausted"
    assert r.calls["total"] == 123
    assert np.array_equal(r.x, x)                       # the best (only) point it saw


def test_exceptions_in_a_python_solver_are_a_failed_run():
    def broken(problem, budget, seed):
        problem.fitness(problem.bounds[0])
        raise ZeroDivisionError("no luck")
    r = armplan.solve("paper-free", solver=broken, seed=1, budget=100)
    assert r.status == "failed"
    assert r.message == "Python: ZeroDivisionError: no luck"
    assert r.calls["total"] == 1
    def wrong_size(problem, budget, seed):
        return np.zeros(3)
    r = armplan.solve("paper-free", solver=wrong_size, seed=1, budget=100)
    assert r.status == "failed" and "expected a 1-D array of 9 values" in r.message
    def outside(problem, budget, seed):
        return problem.bounds[1] + 1
    r = armplan.solve("paper-free", solver=outside, seed=1, budget=100)
    assert r.status == "failed" and "outside its bounds" in r.message


def test_a_solver_cannot_use_uncounted_evaluations():
    def peeks(problem, budget, seed):
        return problem.bounds[0] if problem.criteria(problem.bounds[0]) else None
    r = armplan.solve("paper-free", solver=peeks, seed=1, budget=100)
    assert r.status == "failed"
    assert "criteria() is not available inside a solver's run" in r.message
    assert r.calls["total"] == 0
    def kept(problem, budget, seed):
        kept.view = problem
        return problem.bounds[0]
    armplan.solve("paper-free", solver=kept, seed=1, budget=100)
    with pytest.raises(RuntimeError, match="run that is over"):
        kept.view.fitness(kept.view.bounds[0])    # a view outlives its run: refused


def test_chain_stage_and_bench_records(tmp_path):
    seen = {}

    def nudge(problem, budget, seed):
        """A local stage: from the GA's best, 20 coordinate probes."""
        x = problem.x0.copy()
        seen[seed] = x.copy()
        best = problem.fitness(x)
        lo, hi = problem.bounds
        for i in range(problem.dimension):
            for s in (-1e-3, 1e-3):
                y = x.copy()
                y[i] = min(hi[i], max(lo[i], y[i] + s * (hi[i] - lo[i])))
                f = problem.fitness(y)
                if f < best:
                    best, x = f, y
        return x
    assert armplan.register_solver("nudge", nudge, local=True) == "python:nudge"
    assert "python:nudge" in armplan.solvers()
    out = tmp_path / "bench"
    summary = armplan.bench(scenarios=["paper-free"], solvers=["ga", random_search, "ga>python:nudge"],
                            seeds=2, budget=3000, out=str(out))
    runs = [json.loads(l) for l in open(out / "runs.jsonl")]
    assert sorted({r["solver"] for r in runs}) == ["ga", "ga>python:nudge", "python:random_search"]
    by = {(r["solver"], r["seed"]): r for r in runs}
    for seed in (1, 2):
        rs = by[("python:random_search", seed)]
        assert rs["evaluations"] == 3000 and rs["calls"]["fitness"] == 3000
        ch = by[("ga>python:nudge", seed)]
        # The GA stage is the GA's own run with 90% of the budget (chain.hpp),
        # started from the GA's best; the nudge stage adds 1 + 2 x 9 calls.
        ga = armplan.solve("paper-free", solver="ga", seed=seed, budget=2700)
        assert np.array_equal(seen[seed + 1000003], ga.x)   # stage k's seed: seed + 1000003 k
        assert ch["evaluations"] == ga.calls["total"] + 19
        assert ch["fitness"] <= ga.f
    names = [s["solver"] for s in summary["scenarios"][0]["solvers"]]
    assert set(names) == {"ga", "ga>python:nudge", "python:random_search"}
    # The report of the same folder reads the Python runs like any other.
    assert cli("report", str(out)).returncode == 0


def test_bench_with_ipopt_in_worker_processes_beside_a_python_solver(tmp_path):
    """ga>ipopt in worker processes (the armplan command) and a Python solver
    in this process give the records a bench without workers gives."""
    kw = dict(scenarios=["paper-obstacle"], solvers=["ga>ipopt", random_search], seeds=2,
              budget=2000, jobs=2)
    # The worker: the armplan command behind a script that notes each job.
    wrap, jobs = tmp_path / "worker.sh", tmp_path / "jobs.txt"
    wrap.write_text('#!/bin/sh\necho "$@" >> %s\nexec %s "$@"\n' % (jobs, EXE))
    wrap.chmod(0o755)
    armplan.bench(out=str(tmp_path / "w"), worker=str(wrap), **kw)
    armplan.bench(out=str(tmp_path / "n"), worker=None, **kw)   # every run in this process
    noted = jobs.read_text().splitlines()
    assert len(noted) == 2 and all("--solver ga>ipopt" in l for l in noted)   # Python: here
    assert armplan._armplan_command() == EXE                     # worker="auto" finds it
    def records(d):
        keep = ("scenario", "solver", "seed", "fitness", "x", "calls", "evaluations", "status")
        runs = [json.loads(l) for l in open(d / "runs.jsonl")]
        return sorted(({k: r[k] for k in keep} for r in runs),
                      key=lambda r: (r["solver"], r["seed"]))
    assert records(tmp_path / "w") == records(tmp_path / "n")
    assert len(records(tmp_path / "w")) == 4


class StandIn:
    """What pygmo.problem asks of a user-defined problem, checked by hand."""

    def __init__(self, udp):
        lo, hi = udp.get_bounds()
        self.n = len(lo)
        assert len(hi) == self.n and all(l <= h for l, h in zip(lo, hi))
        self.nic = udp.get_nic()
        self.nec = udp.get_nec() if hasattr(udp, "get_nec") else 0
        self.udp = udp

    def fitness(self, x):
        f = np.asarray(self.udp.fitness(x), dtype=float)
        assert f.shape == (1 + self.nec + self.nic,)
        return f

    def gradient(self, x):
        sp = self.udp.gradient_sparsity()
        assert all(0 <= i < 1 + self.nic and 0 <= j < self.n for i, j in sp)
        assert list(sp) == sorted(sp) and len(set(sp)) == len(sp)   # pagmo's rules
        g = np.asarray(self.udp.gradient(x), dtype=float)
        assert g.shape == (len(sp),)
        return sp, g


def test_pagmo_protocol():
    p = armplan.Problem("paper-obstacle")
    lo, hi = p.bounds
    x = lo + (hi - lo) * 0.4
    udp = armplan.PagmoProblem(p)
    prob = StandIn(udp)
    assert prob.nic == p.num_constraints
    f = prob.fitness(x)
    F, _, c, _ = p.smooth(x, derivatives=False)       # the same value-only pass
    assert f[0] == F and np.array_equal(f[1:], c)
    sp, grad = prob.gradient(x)
    dense = np.zeros((1 + prob.nic, prob.n))
    for (i, j), v in zip(sp, grad):
        dense[i, j] = v
    h = 1e-6
    for j in range(prob.n):
        e = np.zeros(prob.n)
        e[j] = h
        fd = (prob.fitness(x + e) - prob.fitness(x - e)) / (2 * h)
        np.testing.assert_allclose(fd, dense[:, j], rtol=1e-4, atol=1e-5)
    paper = StandIn(armplan.PagmoProblem(p, form="paper"))
    assert paper.nic == 0 and paper.fitness(x)[0] == p.fitness(x)
    assert not armplan.PagmoProblem(p, form="paper").has_gradient()


def _mapped(code, soname):
    """The files of `soname` (liblapack.so.3, libblas.so.3) mapped into a fresh
    Python process after `code` (the kernel's /proc/self/maps, an oracle
    independent of the module's dlinfo) and what the process wrote to stderr."""
    stem = soname.split(".so")[0] + ".so"
    script = code + "\nimport os\nprint('\\n'.join(sorted({os.path.realpath(l.split()[-1]) " \
        f"for l in open('/proc/self/maps') if '/{stem}' in l}})))"
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                       env=os.environ)
    assert r.returncode == 0, r.stderr
    return r.stdout.split(), r.stderr


@pytest.mark.parametrize("soname", ["liblapack.so.3", "libblas.so.3"])
def test_the_reference_blas_lapack_is_loaded_or_its_absence_is_warned(soname):
    """Imported first, armplan loads the reference LAPACK and BLAS its build
    asked for (Ipopt's runs are reproducible); imported after numpy, which
    loaded the system's alternatives, it says so for each that differs."""
    ref = armplan._core._reference_libraries.get(soname)
    if not ref:
        pytest.skip("built with ARMPLAN_REFERENCE_BLAS_LAPACK=OFF")
    first, said = _mapped("import armplan\nimport numpy.linalg", soname)
    assert len(first) == 1 and os.path.dirname(first[0]) == ref, first
    assert "RuntimeWarning" not in said, said
    after, said = _mapped("import numpy.linalg\nimport armplan", soname)
    assert len(after) == 1, after
    if os.path.dirname(after[0]) != ref:  # the alternative is another library
        assert f"RuntimeWarning: armplan: this process uses the {soname} in {after[0]}" in said, said
    else:
        assert f"uses the {soname}" not in said, said


def test_within_limits_is_the_hybrids_last_step_and_a_slower_traversal(tmp_path):
    """within_limits on the CLI hybrid's answer without its last steps
    (arms/n3/1, seed 1, budget 6000; --param max_retime=1 --param tighten=0
    --param fallback_within=0: over a torque limit, the premise) is the
    CLI's answer with them, bit for bit; time_scaled against the closed form
    of a slower traversal (t_T x alpha, the same f_q and f_c, the fitness +
    (alpha - 1) t_T); minimality: 1e-7 less slowing does not keep the
    limits."""
    runs = {}
    # Without the first stage (the collapsed first segment's search): the
    # premise is a seed of the hybrid before it; the steps come after it.
    first = ["--param", "collapse_share=0"]
    for tag, params in (("off", ["--param", "max_retime=1", "--param", "tighten=0",
                                 "--param", "fallback_within=0"]), ("on", [])):
        r = cli("solve", "--scenario", "arms/n3/1", "--solver", "hybrid", "--seed", "1",
                "--budget", "6000", "--threads", "1", *first, *params, "--out", str(tmp_path / tag))
        assert r.returncode == 0, r.stderr
        runs[tag] = json.loads((tmp_path / tag / "solution.json").read_text())
    p = armplan.Problem(armplan.Scenario.load("arms/n3/1"))
    before, after = np.array(runs["off"]["x"]), np.array(runs["on"]["x"])
    assert runs["off"]["verification"]["peak_torque_ratio"] > 1 + 1e-6  # the premise
    assert "retimed" in runs["on"]["message"]
    y, alpha = p.within_limits(before)
    assert 1 < alpha <= 1.01
    assert np.array_equal(y, after)
    assert p.verify(y)["peak_torque_ratio"] <= 1
    assert p.verify(p.time_scaled(before, alpha * (1 - 1e-7)))["peak_torque_ratio"] > 1
    a, b = p.criteria(before), p.criteria(p.time_scaled(before, alpha))
    assert b["t_T"] == pytest.approx(alpha * a["t_T"], rel=1e-12)
    assert b["f_q"] == pytest.approx(a["f_q"], rel=1e-9)
    assert b["f_c"] == pytest.approx(a["f_c"], rel=1e-9)
    assert b["fitness"] - a["fitness"] == pytest.approx((alpha - 1) * a["t_T"], abs=1e-9)
    kept, one = p.within_limits(y)                 # within the limits: itself
    assert np.array_equal(kept, y) and one == 1
    assert p.within_limits(before, max_alpha=1 + 1e-6) is None
    assert p.time_scaled(before, 100.0) is None    # a segment time past its bound
    with pytest.raises(armplan.InputError, match="max_alpha must be a finite number >= 1, got 0.5"):
        p.within_limits(before, max_alpha=0.5)
    with pytest.raises(armplan.InputError, match="alpha must be a finite number > 0"):
        p.time_scaled(before, float("nan"))
