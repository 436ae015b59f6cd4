"""The paper's scalarised multi-objective problem (SLSQP) and the Pareto front (NSGA-II).

Scalarisation of the normalised objectives fhat_i = f_i(x)/f_i(x_start):
  weighted_sum:  F(x) = sum_i w_i fhat_i                       (smooth)
  min_max:       F(x) = max_i w_i fhat_i, solved in epigraph form
                 min t  s.t.  t - w_i fhat_i >= 0                 (smooth constraints)
subject to the constraints of objectives.evaluate (g >= 0) and the box bounds. The solver
works in the scaled variables u = x / x_start.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import NonlinearConstraint, minimize, nnls

from tasks.robot.objectives import N_CON, Evaluation, Model, evaluate


@dataclass
class ScalarProblem:
    """Scalarised problem in scaled variables (u, and t for min_max)."""

    model: Model
    x_scale: np.ndarray
    f_scale: np.ndarray
    weights: np.ndarray
    kind: str
    lb: np.ndarray
    ub: np.ndarray
    _cache: dict[bytes, Evaluation] = field(default_factory=dict)

    @property
    def n(self) -> int:
        return 8 if self.kind == "weighted_sum" else 9

    def ev(self, z: np.ndarray) -> Evaluation:
        key = np.asarray(z[:8], dtype=float).tobytes()
        if key not in self._cache:
            if len(self._cache) > 64:
                self._cache.clear()
            self._cache[key] = evaluate(z[:8] * self.x_scale, self.model)
        return self._cache[key]

    def fhat(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Weighted normalised objectives w_i fhat_i (7,) and their Jacobian (7, 8) in u."""
        e = self.ev(z)
        s = self.weights / self.f_scale
        return s * e.f, (s[:, None] * e.df) * self.x_scale[None, :]

    def objective(self, z: np.ndarray) -> tuple[float, np.ndarray]:
        if self.kind == "weighted_sum":
            v, J = self.fhat(z)
            return float(v.sum()), J.sum(axis=0)
        g = np.zeros(9)
        g[8] = 1.0
        return float(z[8]), g

    def cons(self, z: np.ndarray) -> np.ndarray:
        e = self.ev(z)
        c = e.g.copy()
        if self.kind == "min_max":
            v, _ = self.fhat(z)
            c = np.r_[c, z[8] - v]
        return c

    def cons_jac(self, z: np.ndarray) -> np.ndarray:
        e = self.ev(z)
        J = e.dg * self.x_scale[None, :]
        if self.kind == "min_max":
            _, Jf = self.fhat(z)
            J = np.c_[J, np.zeros(N_CON)]
            J = np.r_[J, np.c_[-Jf, np.ones(7)]]
        return J

    def bounds(self) -> list[tuple[float, float]]:
        b = list(zip(self.lb / self.x_scale, self.ub / self.x_scale, strict=True))
        if self.kind == "min_max":
            b.append((None, None))
        return b


@dataclass
class ScalarResult:
    """Outcome of the SLSQP solve, with per-iteration history in physical units."""

    x: np.ndarray
    success: bool
    message: str
    nit: int
    nfev: int
    history: list[np.ndarray]
    F_history: list[float]
    kkt_residual: float
    multipliers: dict[str, float]
    max_violation: float
    restarts: int = 0


def _run_solver(prob: ScalarProblem, z0: np.ndarray, solver: str, max_iter: int,
                ftol: float, hist: list[np.ndarray]) -> object:
    """One scipy solve from z0, appending every iterate to ``hist``."""
    if solver == "SLSQP":
        return minimize(prob.objective, z0, jac=True, method="SLSQP", bounds=prob.bounds(),
                        constraints=[{"type": "ineq", "fun": prob.cons,
                                      "jac": prob.cons_jac}],
                        callback=lambda zk: hist.append(np.array(zk, dtype=float)),
                        options={"maxiter": max_iter, "ftol": ftol})
    bnds = [(-np.inf if lo is None else lo, np.inf if hi is None else hi)
            for lo, hi in prob.bounds()]
    return minimize(prob.objective, z0, jac=True, method="trust-constr", bounds=bnds,
                    constraints=[NonlinearConstraint(prob.cons, 0.0, np.inf,
                                                     jac=prob.cons_jac)],
                    callback=lambda zk, *_: hist.append(np.array(zk, dtype=float)),
                    options={"maxiter": max_iter, "gtol": ftol ** 0.5, "xtol": ftol})


@dataclass(frozen=True)
class Scalarization:
    """How the objectives are scalarised and solved: ``kind`` of scalarisation with its
    ``weights`` (1), scipy ``solver``, iteration budget ``max_iter``, its ``ftol`` (1), at
    most ``restarts`` warm restarts and the KKT residual ``kkt_tol`` (1) that accepts."""

    weights: np.ndarray
    kind: str
    max_iter: int
    ftol: float
    solver: str = "SLSQP"
    restarts: int = 3
    kkt_tol: float = 1e-3


def solve_scalarized(model: Model, x0: np.ndarray, lb: np.ndarray, ub: np.ndarray,
                     how: Scalarization, x_start: np.ndarray | None = None) -> ScalarResult:
    """Solve the scalarised problem from x0 (scipy SLSQP or trust-constr), check KKT.

    x0 (the paper's start design) fixes the normalisation f_i(x0) and the variable scaling;
    the solve starts from ``x_start`` (default x0). If the solver stops at a point that is
    neither KKT (within kkt_tol) nor feasible, it is warm-restarted from there, at most
    ``restarts`` times, within ``max_iter`` iterations in all.
    """
    weights, kind, max_iter, ftol = how.weights, how.kind, how.max_iter, how.ftol
    solver, restarts, kkt_tol = how.solver, how.restarts, how.kkt_tol
    f0 = evaluate(x0, model, grad=False).f
    f_scale = np.maximum(np.abs(f0), 1e-6)
    prob = ScalarProblem(model, x0.copy(), f_scale, weights, kind, lb, ub)
    z0 = np.ones(8) if x_start is None else np.asarray(x_start, dtype=float) / x0
    if kind == "min_max":
        z0 = np.r_[z0, float(np.max(prob.fhat(z0)[0]))]
    hist = [z0.copy()]
    nit = nfev = 0
    z = z0
    attempt = 0
    for attempt in range(1 + restarts):  # noqa: B007

        sol = _run_solver(prob, z, solver, max_iter - nit, ftol, hist)
        nit += int(sol.nit)
        nfev += int(sol.nfev)
        z = np.asarray(sol.x, dtype=float)
        res, _ = kkt_residual(prob, z)
        viol = max(0.0, -float(np.min(prob.cons(z))))
        # SLSQP can stall in its line search next to a kink of a max-type objective;
        # a warm restart from where it stopped rebuilds its quasi-Newton model
        if (res <= kkt_tol and viol <= 1e-6) or nit >= max_iter:
            break
    z = np.asarray(sol.x, dtype=float)
    if not np.array_equal(hist[-1], z):
        hist.append(z.copy())
    res, mult = kkt_residual(prob, z)
    return ScalarResult(
        x=z[:8] * x0, success=bool(sol.success), message=str(sol.message), nit=nit,
        nfev=nfev, history=[h[:8] * x0 for h in hist],
        F_history=[prob.objective(h)[0] for h in hist], kkt_residual=res, multipliers=mult,
        max_violation=float(max(0.0, -np.min(prob.cons(z)))), restarts=attempt)


def kkt_residual(prob: ScalarProblem, z: np.ndarray, tol: float = 1e-6,
                 tol_c: float = 1e-4) -> tuple[float, dict[str, float]]:
    """Relative KKT stationarity residual at z, |grad F - sum lambda a| / |grad F|.

    Active constraints (c <= tol_c; c is normalised, 1e-4 is e.g. HIC within 0.01 of its
    limit) and active bounds (within tol in scaled variables) get
    multipliers lambda >= 0 fitted by non-negative least squares, so dual feasibility holds
    by construction and inactive constraints carry none (complementary slackness).
    Objectives that are a max of smooth pieces (workspace maxima, slowest joint) may sit on
    a tie at the optimum; there the check uses Clarke's generalised gradient: a convex
    combination of the tied pieces' gradients (weights fitted with the multipliers).
    """
    e = prob.ev(z)
    c = prob.cons(z)
    Jc = prob.cons_jac(z)
    s = prob.weights / prob.f_scale
    xs = prob.x_scale
    A_cols: list[np.ndarray] = []
    names: list[str] = []
    groups: list[list[int]] = []
    n = prob.n
    if prob.kind == "weighted_sum":
        b = np.zeros(n)
        for i in range(7):
            if i in e.df_pieces:
                grp = []
                for j, gk in enumerate(e.df_pieces[i]):
                    grp.append(len(A_cols))
                    A_cols.append(s[i] * gk * xs)
                    names.append(f"theta_f{i + 1}_{j}")
                groups.append(grp)
            else:
                b += s[i] * e.df[i] * xs
        b = -b
        gF = prob.objective(z)[1]
    else:
        gF = np.zeros(n)
        gF[8] = 1.0
        b = -gF  # the columns below carry the minus sign of -sum lambda a
        for i in range(7):
            if i in e.df_pieces and c[N_CON + i] <= tol_c:
                for j, gk in enumerate(e.df_pieces[i]):
                    A_cols.append(-np.r_[-s[i] * gk * xs, 1.0])
                    names.append(f"c{N_CON + i}_{j}")
                c = c.copy()
                c[N_CON + i] = np.inf  # replaced by its pieces
    for k in np.flatnonzero(c <= tol_c):
        A_cols.append(-Jc[k])
        names.append(f"c{k}")
    for i, (lo, hi) in enumerate(prob.bounds()):
        if lo is not None and z[i] - lo <= tol:
            A_cols.append(-np.eye(n)[i])
            names.append(f"lb{i}")
        elif hi is not None and hi - z[i] <= tol:
            A_cols.append(np.eye(n)[i])
            names.append(f"ub{i}")
    if not A_cols:
        return float(np.linalg.norm(b) / max(np.linalg.norm(gF), 1e-300)), {}
    A = np.array(A_cols).T
    rho = 1e3 * max(1.0, float(np.abs(A).max()))
    rows = [A]
    rhs = [b]
    for grp in groups:
        r = np.zeros(A.shape[1])
        r[grp] = rho
        rows.append(r[None, :])
        rhs.append(np.array([rho]))
    lam, _ = nnls(np.vstack(rows), np.concatenate(rhs), maxiter=50 * A.shape[1])
    resid = float(np.linalg.norm(A @ lam - b))
    return resid / max(np.linalg.norm(gF), 1e-300), dict(zip(names, lam.tolist(),
                                                             strict=True))


def non_dominated(F: np.ndarray) -> np.ndarray:
    """Boolean mask of the rows of F (n, k) not dominated by any other row (minimisation)."""
    le = np.all(F[:, None, :] <= F[None, :, :], axis=2)
    lt = np.any(F[:, None, :] < F[None, :, :], axis=2)
    dominates = le & lt  # dominates[i, j]: row i dominates row j
    return ~np.any(dominates, axis=0)


def pareto_front(model: Model, x0: np.ndarray, lb: np.ndarray, ub: np.ndarray,
                 pop_size: int, n_gen: int, seed: int
                 ) -> tuple[np.ndarray, np.ndarray, int]:
    """NSGA-II (pymoo) Pareto set X (n, 8), objectives F (n, 7) and evaluations used.

    Objectives are the normalised f_i/f_i(start); constraints g >= 0 become pymoo's
    G = -g <= 0. The start design seeds one member of the initial population.
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.population import Population
    from pymoo.core.problem import ElementwiseProblem
    from pymoo.optimize import minimize as pymoo_minimize

    f0 = np.maximum(np.abs(evaluate(x0, model, grad=False).f), 1e-6)
    scale = x0.copy()
    count = [0]

    class Design(ElementwiseProblem):
        def __init__(self) -> None:
            super().__init__(n_var=8, n_obj=7, n_ieq_constr=N_CON, xl=lb / scale, xu=ub / scale)

        def _evaluate(self, u, out, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003
            count[0] += 1
            e = evaluate(np.asarray(u) * scale, model, grad=False)
            out["F"] = e.f / f0
            out["G"] = -e.g

    problem = Design()
    rng = np.random.default_rng(seed)
    X = lb / scale + rng.random((pop_size, 8)) * (ub - lb) / scale
    X[0] = 1.0
    algo = NSGA2(pop_size=pop_size, sampling=Population.new("X", X))
    res = pymoo_minimize(problem, algo, ("n_gen", n_gen), seed=seed, verbose=False)
    if res.X is None:
        return np.zeros((0, 8)), np.zeros((0, 7)), count[0]
    Xs = np.atleast_2d(res.X) * scale
    Fs = np.atleast_2d(res.F)
    order = np.argsort(Fs[:, 1])
    return Xs[order], Fs[order], count[0]
