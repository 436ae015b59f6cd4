"""Barrier interior-point method of the seed paper (section 3.2.1, eq. 31-33).

A sequence of equality-constrained subproblems

    min_z  F(z) + mu_k * sum_i phi(c_i(z))   s.t.  h(z) = 0

is solved by an SQP engine from scipy (SLSQP, or trust-constr's equality-constrained
SQP), each warm-started from the previous solution, with mu_{k+1} = b mu_k, 0.25 < b < 1
(eq. 33). The barrier term phi is

* the modified barrier of eq. 32 while any inequality is violated (c_i <= 0): phi = 1 - c
  for c <= 0 and 1 - tanh(c) for c > 0 (continuous with continuous slope at c = 0, defined
  everywhere, so an infeasible initial guess is accepted). Eq. 32 as printed subtracts the
  sum; the term must be added for the barrier to penalise violation (it is "monotonic
  towards the constraints satisfaction"), which is what is implemented;
* the logarithmic barrier of eq. 31, phi = -ln c, once all c_i > 0 and the equalities
  hold to ``log_switch_tol`` (a point violating the dynamics is not "inside"). Outside c >= delta a
  quadratic extension (C2 at delta) keeps the merit finite for line-search trial points;
  delta = 1e-2 mu, far below the barrier minimiser's c ~ mu / lambda.

While the modified barrier leaves a violation, mu is raised by 1/b (an exact-penalty
argument: the minimiser is feasible once mu exceeds the multipliers) up to ``mu_max``;
if the violation persists there, the request is reported ``infeasible`` with the best
violation reached. This raise is our addition: the paper does not say how mu is handled
before feasibility.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np
from scipy.optimize import NonlinearConstraint, minimize
from scipy.sparse import csr_matrix, diags

Engine = Literal["slsqp", "trust-constr"]


class BarrierProblem(Protocol):
    """What the barrier method needs of an NLP (all in scaled variables)."""

    n: int

    def cost(self, z: np.ndarray) -> tuple[float, np.ndarray]: ...
    def cost_hess_diag(self) -> np.ndarray: ...
    def eq(self, z: np.ndarray) -> np.ndarray: ...
    def eq_jac(self, z: np.ndarray) -> np.ndarray: ...
    def ineq(self, z: np.ndarray) -> np.ndarray: ...
    def ineq_jac(self, z: np.ndarray) -> np.ndarray: ...
    def ineq_hess(self, z: np.ndarray, w: np.ndarray) -> np.ndarray: ...


# --------------------------------------------------------------------------------------
# barrier functions phi(c), phi'(c), phi''(c)
# --------------------------------------------------------------------------------------
def log_barrier(c: np.ndarray, delta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """-ln c (eq. 31) with a C2 quadratic extension below c = delta."""
    c = np.asarray(c, dtype=float)
    inside = c >= delta
    cs = np.where(inside, c, delta)
    d = c - delta
    phi = np.where(inside, -np.log(cs), -math.log(delta) - d / delta + d**2 / (2 * delta**2))
    d1 = np.where(inside, -1.0 / cs, -1.0 / delta + d / delta**2)
    d2 = np.where(inside, 1.0 / cs**2, 1.0 / delta**2)
    return phi, d1, d2


def modified_barrier(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 32: 1 - c for c <= 0, 1 - tanh(c) for c > 0 (added to the cost)."""
    c = np.asarray(c, dtype=float)
    th = np.tanh(np.maximum(c, 0.0))
    sech2 = 1.0 - th**2
    phi = np.where(c <= 0.0, 1.0 - c, 1.0 - th)
    d1 = np.where(c <= 0.0, -1.0, -sech2)
    d2 = np.where(c <= 0.0, 0.0, 2.0 * th * sech2)
    return phi, d1, d2


# --------------------------------------------------------------------------------------
@dataclass
class BarrierOptions:
    """Settings of the outer loop and its SQP engine (dimensionless, scaled problem)."""

    mu0: float = 1e-2
    b: float = 0.3
    mu_final: float = 1e-7
    mu_max: float = 1e3
    max_outer: int = 40
    engine: Engine = "trust-constr"
    sub_maxiter: int = 300
    sub_tol: float = 1e-10
    sub_tol_mu: float = 0.0  # intermediate subproblems: tol = max(sub_tol, sub_tol_mu * mu)
    eq_tol: float = 1e-8
    log_switch_tol: float = 1e-6
    sparse: bool = True  # trust-constr: pass sparse Jacobian/Hessian (the NLP is block-sparse)
    time_limit: float = 600.0


@dataclass
class BarrierResult:
    """Outcome of :func:`barrier_solve`; ``history`` has one dict per outer iteration."""

    z: np.ndarray
    status: Literal["ok", "not_converged", "infeasible"]
    message: str
    history: list[dict[str, float]] = field(default_factory=list)
    n_outer: int = 0
    n_inner: int = 0
    best_violation: float = math.inf


def solve_subproblem(prob: BarrierProblem, z: np.ndarray, mu: float, kind: str,
                opt: BarrierOptions, tol: float | None = None) -> tuple[np.ndarray, int, bool, str]:
    """Solve one equality-constrained barrier subproblem; returns (z, nit, success, msg)."""
    delta = 1e-2 * mu
    tol = opt.sub_tol if tol is None else tol

    def phi(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if kind == "log":
            return log_barrier(c, delta)
        if kind == "modified":
            return modified_barrier(c)
        zero = np.zeros_like(c)
        return zero, zero, zero

    def fun(x: np.ndarray) -> tuple[float, np.ndarray]:
        F, g = prob.cost(x)
        if kind == "none":
            return F, g
        c = prob.ineq(x)
        p0, p1, _ = phi(c)
        return F + mu * float(np.sum(p0)), g + mu * (prob.ineq_jac(x).T @ p1)

    def hess(x: np.ndarray) -> np.ndarray:
        H = np.diag(prob.cost_hess_diag())
        if kind == "none":
            return H
        c = prob.ineq(x)
        _, p1, p2 = phi(c)
        Jc = prob.ineq_jac(x)
        return H + mu * ((Jc.T * p2) @ Jc + prob.ineq_hess(x, p1))

    if opt.engine == "slsqp":
        res = minimize(fun, z, jac=True, method="SLSQP",
                       constraints=[{"type": "eq", "fun": prob.eq, "jac": prob.eq_jac}],
                       options={"maxiter": opt.sub_maxiter, "ftol": tol})
        return res.x, int(res.nit), bool(res.success), str(res.message)
    n = prob.n
    zero_h = csr_matrix((n, n))
    eq_jac = prob.eq_jac
    hess_fn = hess
    if opt.sparse:
        def eq_jac(x: np.ndarray) -> csr_matrix:
            return csr_matrix(prob.eq_jac(x))

        def hess_fn(x: np.ndarray) -> csr_matrix:
            H = diags(prob.cost_hess_diag())
            if kind == "none":
                return csr_matrix(H)
            c = prob.ineq(x)
            _, p1, p2 = phi(c)
            Jc = csr_matrix(prob.ineq_jac(x))
            Hc = diags(np.diag(prob.ineq_hess(x, p1)))
            return csr_matrix(H + mu * ((Jc.T @ diags(p2) @ Jc) + Hc))
    con = NonlinearConstraint(prob.eq, 0.0, 0.0, jac=eq_jac, hess=lambda x, v: zero_h)
    res = minimize(fun, z, jac=True, hess=hess_fn, method="trust-constr", constraints=[con],
                   options={"maxiter": opt.sub_maxiter, "gtol": tol,
                            "xtol": 1e-14, "verbose": 0})
    ok = res.status in (1, 2)
    return res.x, int(res.nit), ok, str(res.message)


def barrier_solve(prob: BarrierProblem, z0: np.ndarray, opt: BarrierOptions,
                  cost_scale: float = 1.0) -> BarrierResult:
    """Run the barrier method from z0 (feasible or not). ``cost_scale`` converts F to J."""
    t_start = time.perf_counter()
    z = np.array(z0, dtype=float)
    mu = opt.mu0
    hist: list[dict[str, float]] = []
    n_inner = 0
    best_viol = math.inf
    best_z = z
    at_cap = 0
    status: Literal["ok", "not_converged", "infeasible"] = "not_converged"
    message = f"barrier method stopped after {opt.max_outer} outer iterations"
    for k in range(opt.max_outer):
        inside = np.all(prob.ineq(z) > 0.0) and np.max(np.abs(prob.eq(z))) <= opt.log_switch_tol
        kind = "log" if inside else "modified"
        last = mu <= opt.mu_final * (1 + 1e-12)
        tol = opt.sub_tol if last else max(opt.sub_tol, opt.sub_tol_mu * mu)
        z, nit, success, sub_msg = solve_subproblem(prob, z, mu, kind, opt, tol)
        n_inner += nit
        c = prob.ineq(z)
        viol = float(np.max(np.maximum(-c, 0.0))) if c.size else 0.0
        defect = float(np.max(np.abs(prob.eq(z))))
        F = prob.cost(z)[0]
        hist.append({"mu": mu, "cost": F * cost_scale, "max_defect": defect,
                     "max_violation": viol, "sqp_iterations": float(nit),
                     "log_barrier": float(kind == "log"), "sub_success": float(success)})
        feasible = bool(np.all(c > 0.0))
        if defect <= 1e3 * opt.eq_tol and viol < best_viol:
            best_viol, best_z = viol, z
        if kind == "log" and feasible and mu <= opt.mu_final * (1 + 1e-12):
            if defect <= opt.eq_tol:
                status, message = "ok", (f"converged: mu={mu:.3g}, max defect {defect:.2e}, "
                                         f"{k + 1} outer / {n_inner} SQP iterations")
            else:
                message = (f"barrier path done but defect {defect:.2e} > {opt.eq_tol:.1e} "
                           f"(last SQP: {sub_msg})")
            break
        if kind == "modified" and not feasible:
            if mu >= opt.mu_max:
                at_cap += 1
                if at_cap >= 2:
                    status = "infeasible"
                    message = (f"no feasible point: best max violation {best_viol:.3e} "
                               f"(in units of the scaled constraint c) at mu={mu:.3g}")
                    z = best_z
                    break
            mu = min(mu / opt.b, opt.mu_max)
        else:
            mu = max(mu * opt.b, opt.mu_final)
        if time.perf_counter() - t_start > opt.time_limit:
            message = f"time limit {opt.time_limit:.0f} s reached after {k + 1} outer iterations"
            break
    return BarrierResult(z=z, status=status, message=message, history=hist,
                         n_outer=len(hist), n_inner=n_inner, best_violation=best_viol)
