"""pagmo's user-defined-problem protocol over an armplan Problem, so that
``pygmo.problem(armplan.PagmoProblem(p))`` works unchanged (pygmo is not in
Debian: tests/python checks the protocol's shapes and values with a small
pure-Python stand-in).

form="smooth" (default): the smooth constrained form, fitness(x) = [F, c_1,
..., c_m] with c <= 0 (pagmo's inequality convention), exact gradient with
its dense sparsity pattern. form="paper": fitness(x) = [f], the paper
fitness (may be +inf), no gradient.
"""


class PagmoProblem:
    def __init__(self, problem, form="smooth"):
        if form not in ("smooth", "paper"):
            raise ValueError("form: 'smooth' or 'paper', got %r" % (form,))
        self.problem = problem
        self.form = form

    def get_name(self):
        return "armplan " + self.problem.name + " (" + self.form + ")"

    def get_bounds(self):
        lo, hi = self.problem.bounds
        return (lo, hi)

    def get_nobj(self):
        return 1

    def get_nec(self):
        return 0

    def get_nic(self):
        return self.problem.num_constraints if self.form == "smooth" else 0

    def fitness(self, x):
        import numpy as np

        if self.form == "paper":
            return np.array([self.problem.fitness(x)])
        F, _, c, _ = self.problem.smooth(x, derivatives=False)
        return np.concatenate(([F], c))

    # pagmo looks for gradient() only where it exists: the paper form has none.
    def has_gradient(self):
        return self.form == "smooth"

    def gradient(self, x):
        if self.form != "smooth":
            raise NotImplementedError("the paper fitness has no gradient (form='smooth' has)")
        import numpy as np
        _, g, _, J = self.problem.smooth(x, derivatives=True)
        return np.concatenate((g, J.ravel()))

    def gradient_sparsity(self):
        n = self.problem.dimension
        rows = 1 + self.get_nic()
        return [(i, j) for i in range(rows) for j in range(n)]
