"""Barrier interior-point method of the seed paper (section 3.2.1, eq. 31-33).

A sequence of equality-constrained subproblems

    min_z  F(z) + mu_k * sum_i phi(c_i(z))   s.t.  h(z) = 0

is solved by an SQP engine, each warm-started from the previous solution, with
mu_{k+1} = b mu_k, 0.25 < b < 1 (eq. 33). Engines: ``newton`` (ours, the default: exact-
Hessian Newton steps on the sparse KKT system with an l1-merit line search, see
:func:`newton_subproblem`; each log subproblem starts on the barrier path extrapolated
from the two previous solutions), or scipy's SLSQP / trust-constr for comparison. The
barrier term phi is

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

``mu_update="adaptive"`` (ours; the orbit task's default, newton engine with primal-dual
curvature): once every c_i > 0 (the equalities need not hold), Mehrotra predictor-corrector
steps choose the weight at every Newton step down to mu_final (:func:`adaptive_path`), and
the mu_final subproblem is then solved as in the monotone rules, to the same tolerance, so
the result is the same barrier minimiser. If the complementarity grows instead (no interior
optimum), the superlinear rule runs from the same start.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np
from scipy.linalg import get_lapack_funcs
from scipy.optimize import NonlinearConstraint, minimize
from scipy.sparse import csc_matrix, csr_matrix, diags
from scipy.sparse.linalg import splu

Engine = Literal["newton", "slsqp", "trust-constr"]
_GBTRF, _GBTRS = get_lapack_funcs(("gbtrf", "gbtrs"), (np.zeros(1),))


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


class SparseBarrierProblem(BarrierProblem, Protocol):
    """What the Newton engine needs in addition: sparse Jacobians, diagonal c Hessians."""

    n_eq: int
    eq_jac_pattern: tuple[np.ndarray, np.ndarray]  # (rows, cols) of dh/dz's nonzeros
    ineq_cols: np.ndarray  # (n_ineq, b): the variables constraint i depends on
    # optional: kkt_order, a permutation of [z; lam] that makes the KKT matrix banded;
    # cost_hess_blocks() -> (cols (nb, b), values (nb, b, b)) or None: the constant
    # off-diagonal part of the cost Hessian (the Hessian is diag + these blocks)

    def eq_jac_values(self, z: np.ndarray) -> np.ndarray: ...
    def ineq_grad_blocks(self, z: np.ndarray) -> np.ndarray: ...
    def ineq_hess_diag(self, z: np.ndarray, w: np.ndarray) -> np.ndarray: ...


# --------------------------------------------------------------------------------------
# barrier functions phi(c), phi'(c), phi''(c)
# --------------------------------------------------------------------------------------
def log_barrier(c: np.ndarray, delta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """-ln c (eq. 31) with a C2 quadratic extension below c = delta."""
    c = np.asarray(c, dtype=float)
    inside = c >= delta
    if inside.all():  # the common case, same values as below
        return -np.log(c), -1.0 / c, 1.0 / c**2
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


RESTORE_MARGIN = 1e-2  # target c >= this in the restoration phase (scaled constraint units)


def restoration_penalty(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quadratic exterior penalty 1/2 max(0, eps - c)^2 with eps = RESTORE_MARGIN.

    Zero (and flat) once c >= eps, so, unlike eq. 32's tanh branch, it never trades a
    violation at one node for margin at another; its minimiser approaches the constraint
    set from outside and, with the margin eps, lands inside once mu exceeds the multipliers
    over eps. Our addition: used only when the modified barrier gives up.
    """
    c = np.asarray(c, dtype=float)
    e = np.maximum(RESTORE_MARGIN - c, 0.0)
    return 0.5 * e**2, -e, (e > 0.0).astype(float)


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
    sparse: bool = True  # trust-constr: sparse Jacobian/Hessian (needs a SparseBarrierProblem)
    extrapolate: bool = True  # start each log subproblem on the extrapolated barrier path
    # feasibility restoration before declaring a request infeasible (reliable with the newton
    # and trust-constr engines; SLSQP's dense quasi-Newton breaks down at the large weights)
    restore: bool = True
    restore_mu_max: float = 1e12  # largest exterior-penalty weight of the restoration
    time_limit: float = 600.0
    # decrease of mu once feasible: "linear" mu b (eq. 33) or "superlinear"
    # min(b mu, mu^mu_power) (IPOPT's monotone Fiacco-McCormick rule; ours)
    # "adaptive": once inside, Mehrotra predictor-corrector steps choose mu at every Newton
    # step down to mu_final (newton engine with primal_dual; ours, :func:`adaptive_path`)
    mu_update: Literal["linear", "superlinear", "adaptive"] = "linear"
    mu_power: float = 1.5
    # newton engine: primal-dual curvature lam / c of the log barrier (multipliers carried
    # from one barrier weight to the next) instead of the primal mu / c^2
    primal_dual: bool = False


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
    restoration_used: bool = False  # the feasibility restoration (our addition) ran


def cost_hess_blocks(prob: BarrierProblem) -> tuple[np.ndarray, np.ndarray] | None:
    """The problem's off-diagonal cost-Hessian blocks (cols, values), or None."""
    f = getattr(prob, "cost_hess_blocks", None)
    return None if f is None else f()


def cost_hessian_sparse(prob: BarrierProblem) -> csr_matrix:
    """Constant cost Hessian: its diagonal plus the optional off-diagonal blocks."""
    H = diags(prob.cost_hess_diag()).tocsr()
    blk = cost_hess_blocks(prob)
    if blk is not None:
        cols, vals = blk
        b = cols.shape[1]
        r = np.broadcast_to(cols[:, :, None], cols.shape + (b,)).ravel()
        c = np.broadcast_to(cols[:, None, :], cols.shape + (b,)).ravel()
        H = H + csr_matrix((vals.ravel(), (r, c)), shape=(prob.n, prob.n))
    return H


def solve_subproblem(prob: BarrierProblem, z: np.ndarray, mu: float, kind: str,
                     opt: BarrierOptions, tol: float | None = None,
                     warm: dict | None = None) -> tuple[np.ndarray, int, bool, str]:
    """Solve one equality-constrained barrier subproblem; returns (z, nit, success, msg).

    ``kind``: "log" (eq. 31), "modified" (eq. 32), "restore" (exterior penalty) or "none".
    """
    tol = opt.sub_tol if tol is None else tol
    phi = _phi_fn(kind, mu)

    def fun(x: np.ndarray) -> tuple[float, np.ndarray]:
        F, g = prob.cost(x)
        if kind == "none":
            return F, g
        c = prob.ineq(x)
        p0, p1, _ = phi(c)
        return F + mu * float(np.sum(p0)), g + mu * (prob.ineq_jac(x).T @ p1)

    H_cost = cost_hessian_sparse(prob).toarray() if opt.engine != "newton" else None

    def hess(x: np.ndarray) -> np.ndarray:
        H = H_cost.copy()
        if kind == "none":
            return H
        c = prob.ineq(x)
        _, p1, p2 = phi(c)
        Jc = prob.ineq_jac(x)
        return H + mu * ((Jc.T * p2) @ Jc + prob.ineq_hess(x, p1))

    if opt.engine == "newton":
        return newton_subproblem(prob, z, mu, kind, opt, tol, warm)  # type: ignore[arg-type]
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
        sp: SparseBarrierProblem = prob  # type: ignore[assignment]

        def eq_jac(x: np.ndarray) -> csr_matrix:
            return eq_jac_csr(sp, x)

        H_sp = cost_hessian_sparse(sp)

        def hess_fn(x: np.ndarray) -> csr_matrix:
            H = H_sp
            if kind == "none":
                return csr_matrix(H)
            c = sp.ineq(x)
            _, p1, p2 = phi(c)
            Jc = ineq_jac_csr(sp, x)
            Hc = diags(sp.ineq_hess_diag(x, p1))
            return csr_matrix(H + mu * ((Jc.T @ diags(p2) @ Jc) + Hc))
    con = NonlinearConstraint(prob.eq, 0.0, 0.0, jac=eq_jac, hess=lambda x, v: zero_h)
    res = minimize(fun, z, jac=True, hess=hess_fn, method="trust-constr", constraints=[con],
                   options={"maxiter": opt.sub_maxiter, "gtol": tol,
                            "xtol": 1e-14, "verbose": 0})
    ok = res.status in (1, 2)
    return res.x, int(res.nit), ok, str(res.message)


def _phi_fn(kind: str, mu: float):  # noqa: ANN202
    """phi, phi', phi'' of the barrier kind ("log", "modified", "restore" or "none")."""
    delta = 1e-2 * mu

    def phi(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if kind == "log":
            return log_barrier(c, delta)
        if kind == "modified":
            return modified_barrier(c)
        if kind == "restore":
            return restoration_penalty(c)
        zero = np.zeros_like(c)
        return zero, zero, zero
    return phi


def eq_jac_csr(prob: SparseBarrierProblem, z: np.ndarray) -> csr_matrix:
    """dh/dz as a sparse matrix (n_eq, n) from the problem's fixed pattern."""
    rows, cols = prob.eq_jac_pattern
    return csr_matrix((prob.eq_jac_values(z), (rows, cols)), shape=(prob.n_eq, prob.n))


def ineq_jac_csr(prob: SparseBarrierProblem, z: np.ndarray) -> csr_matrix:
    """dc/dz as a sparse matrix (n_ineq, n): constraint i on its variables ineq_cols[i]."""
    ic = np.asarray(prob.ineq_cols)
    rows = np.repeat(np.arange(ic.shape[0]), ic.shape[1])
    return csr_matrix((prob.ineq_grad_blocks(z).ravel(), (rows, ic.ravel())),
                      shape=(ic.shape[0], prob.n))


class _KKTAssembler:
    """Fixed CSC pattern of the KKT matrix [[H, A^T], [A, 0]] of a SparseBarrierProblem.

    H = diag(d) + sum_i (3x3 or b x b block of constraint i on its own variables); A has the
    problem's fixed Jacobian pattern. Values are scattered into the pattern with one
    ``np.bincount`` per iteration (no sparse-matrix algebra in the loop).
    """

    def __init__(self, prob: SparseBarrierProblem) -> None:
        n, m = prob.n, prob.n_eq
        jr, jc = prob.eq_jac_pattern
        ic = np.asarray(prob.ineq_cols)
        b = ic.shape[1]
        hr = np.broadcast_to(ic[:, :, None], ic.shape + (b,)).ravel()
        hc = np.broadcast_to(ic[:, None, :], ic.shape + (b,)).ravel()
        blk = cost_hess_blocks(prob)
        self.cost_vals = np.zeros(0)
        cr = cc = np.zeros(0, dtype=np.int64)
        if blk is not None:  # constant off-diagonal cost blocks
            bc, bv = blk
            bb = bc.shape[1]
            cr = np.broadcast_to(bc[:, :, None], bc.shape + (bb,)).ravel()
            cc = np.broadcast_to(bc[:, None, :], bc.shape + (bb,)).ravel()
            self.cost_vals = np.asarray(bv, dtype=float).ravel()
        rows = np.concatenate([np.arange(n), hr, cr, n + jr, jc])
        cols = np.concatenate([np.arange(n), hc, cc, jc, n + jr])
        N = n + m
        order = getattr(prob, "kkt_order", None)  # band-friendly order of [z; lam], if any
        self.order = None if order is None else np.asarray(order)
        if self.order is not None:
            pos = np.empty(N, dtype=np.int64)
            pos[self.order] = np.arange(N)
            rows, cols = pos[rows], pos[cols]
        lin = cols.astype(np.int64) * N + rows
        uniq, inv = np.unique(lin, return_inverse=True)
        self.map = inv
        self.nnz = len(uniq)
        self.N = N
        self.indices = (uniq % N).astype(np.int32)
        self.indptr = np.searchsorted(uniq // N, np.arange(N + 1)).astype(np.int32)
        # LAPACK's banded LU storage of the (ordered) pattern, lo extra rows for the
        # pivoting: ab[lo + up + i - j, j] = M[i, j]; band_map sends each value to its slot
        col = np.repeat(np.arange(N), np.diff(self.indptr))
        row = self.indices.astype(np.int64)
        self.band = (int(np.max(row - col, initial=0)), int(np.max(col - row, initial=0)))
        lo, up = self.band
        self.band_shape = (2 * lo + up + 1, N)
        self.band_map = ((lo + up + row - col) * N + col)[inv]
        # constant pieces the Newton steps reuse
        self.icols = ic
        self.icols_unique = bool(np.unique(ic).size == ic.size)
        self.hdiag0 = np.asarray(prob.cost_hess_diag(), dtype=float).copy()
        self.blocks = blk

    def matrix(self, hdiag: np.ndarray, hblocks: np.ndarray, jvals: np.ndarray) -> csc_matrix:
        """KKT matrix from the diagonal, the constraint blocks (nc, b, b) and A's values."""
        vals = np.concatenate([hdiag, hblocks.ravel(), self.cost_vals, jvals, jvals])
        data = np.bincount(self.map, weights=vals, minlength=self.nnz)
        return csc_matrix((data, self.indices, self.indptr), shape=(self.N, self.N))

    def factor(self, hdiag: np.ndarray, hblocks: np.ndarray,
               jvals: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
        """Factor the KKT matrix once; returns rhs -> M^-1 rhs (rhs, x in the problem's
        order). SuperLU (COLAMD) without a band order; in the problem's band order LAPACK's
        banded LU with partial pivoting (gbtrf/gbtrs, what scipy.linalg.solve_banded runs;
        the element-by-element order keeps the band ~20 wide), the band filled straight
        from the values. Raises LinAlgError on a singular matrix."""
        if self.order is None:
            return splu(self.matrix(hdiag, hblocks, jvals)).solve
        lo, up = self.band
        vals = np.concatenate([hdiag, hblocks.ravel(), self.cost_vals, jvals, jvals])
        ab = np.bincount(self.band_map, weights=vals,
                         minlength=self.band_shape[0] * self.N).reshape(self.band_shape)
        lu, piv, info = _GBTRF(ab, lo, up, overwrite_ab=True)
        if info > 0:
            raise np.linalg.LinAlgError("singular matrix")
        order = self.order

        def solve(rhs: np.ndarray) -> np.ndarray:
            y, _ = _GBTRS(lu, lo, up, rhs[order], piv)
            x = np.empty_like(rhs)
            x[order] = y
            return x
        return solve

    def solve(self, M: csc_matrix, rhs: np.ndarray) -> np.ndarray:
        """Solve M x = rhs by SuperLU for a matrix from :meth:`matrix` (in the band order
        if the problem has one; rhs, x in the problem's order). For tests, diagnostics."""
        if self.order is None:
            return splu(M).solve(rhs)
        x = np.empty_like(rhs)
        x[self.order] = splu(M).solve(rhs[self.order])
        return x


def _assembler(prob: SparseBarrierProblem) -> _KKTAssembler:
    """The KKT pattern of ``prob``, built once and kept on the problem object."""
    kkt = getattr(prob, "_kkt_assembler", None)
    if kkt is None:
        kkt = _KKTAssembler(prob)
        prob._kkt_assembler = kkt  # type: ignore[attr-defined]
    return kkt


def _scatter_add(kkt: _KKTAssembler, g: np.ndarray, blocks: np.ndarray) -> np.ndarray:
    """g[ineq_cols] += blocks (nc, b), in place; one scatter when each variable is in one
    constraint at most (np.add.at otherwise). Returns g."""
    if kkt.icols_unique:
        g[kkt.icols] += blocks
    else:
        np.add.at(g, kkt.icols, blocks)
    return g


@dataclass
class NewtonSystem:
    """Gradient and Hessian pieces of cost + barrier at one point (scaled problem).

    H = diag(hd) + blocks hb (n_ineq, b, b) on each constraint's variables + the constant
    cost blocks; ``sigma`` is the barrier's curvature weight along each constraint
    gradient (mu phi'' primal, lambda / c primal-dual).
    """

    g: np.ndarray
    hd: np.ndarray
    hb: np.ndarray
    G: np.ndarray
    sigma: np.ndarray


def _newton_system(prob: SparseBarrierProblem, z: np.ndarray, c: np.ndarray, mu: float,
                   phi, lam: np.ndarray | None) -> NewtonSystem:  # noqa: ANN001
    """Cost + mu sum phi(c) at z: gradient and Hessian pieces. With multipliers ``lam``
    (primal-dual log barrier) the curvature mu / c^2 becomes lam / c, and the constraint
    Hessians are weighted by -lam instead of mu phi'(c) = -mu / c."""
    _, g = prob.cost(z)
    kkt = _assembler(prob)
    icols = kkt.icols
    hd = kkt.hdiag0.copy()
    if phi is None:
        nb = icols.shape[1]
        return NewtonSystem(g, hd, np.zeros(icols.shape + (nb,)), np.zeros(icols.shape),
                            np.zeros(icols.shape[0]))
    _, p1, p2 = phi(c)
    G = prob.ineq_grad_blocks(z)  # (nc, b)
    _scatter_add(kkt, g, mu * p1[:, None] * G)
    w, sigma = mu * p1, mu * p2
    if lam is not None:
        w, sigma = -lam, lam / c
    hd += prob.ineq_hess_diag(z, w)
    hb = sigma[:, None, None] * G[:, :, None] * G[:, None, :]
    return NewtonSystem(g, hd, hb, G, sigma)


def _decrement(prob: SparseBarrierProblem, sysm: NewtonSystem, dz: np.ndarray) -> float:
    """Newton decrement dz' H dz of the step dz."""
    kkt = _assembler(prob)
    dec = float(sysm.hd @ dz**2)
    dec += float(sysm.sigma @ np.einsum("ib,ib->i", sysm.G, dz[kkt.icols]) ** 2)
    blk = kkt.blocks
    if blk is not None:
        dzb = dz[blk[0]]
        dec += float(np.einsum("ki,kij,kj->", dzb, blk[1], dzb))
    return dec


def _fraction_to_boundary(prob: SparseBarrierProblem, z: np.ndarray, dz: np.ndarray,
                          c: np.ndarray, tau: float) -> float:
    """Largest alpha in 1, 1/2, 1/4, ... with c(z + alpha dz) >= (1 - tau) c(z)."""
    alpha = 1.0
    for _ in range(60):
        if np.all(prob.ineq(z + alpha * dz) >= (1.0 - tau) * c):
            break
        alpha *= 0.5
    return alpha


def _boundary_step(prob: SparseBarrierProblem, z: np.ndarray, dz: np.ndarray,
                   c: np.ndarray, tau: float) -> float:
    """Largest alpha in (0, 1] with c(z + alpha dz) >= (1 - tau) c(z), from the quadratic
    model c + alpha dc + alpha^2 q (q = dz' Hess(c_i) dz / 2, exact for the quadratic
    thrust constraints); checked on c itself, halved while the check fails."""
    kkt = _assembler(prob)
    dzb = dz[kkt.icols]
    dc = np.einsum("ib,ib->i", prob.ineq_grad_blocks(z), dzb)
    hd = prob.ineq_hess_diag(z, np.ones(len(c)))
    q = 0.5 * np.einsum("ib,ib->i", hd[kkt.icols], dzb**2) if kkt.icols_unique else 0.0 * c
    e = tau * c  # need q a^2 + dc a + e >= 0 on [0, alpha]
    disc = np.sqrt(np.maximum(dc**2 - 4.0 * q * e, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        roots = np.where(np.abs(q) > 1e-14 * np.abs(dc), (-dc - disc) / (2.0 * q),
                         -e / dc)  # q < 0: the positive root; q ~ 0: the linear one
    roots = roots[np.isfinite(roots) & (roots > 0.0)]
    alpha = min(1.0, float(np.min(roots))) if roots.size else 1.0
    for _ in range(60):
        if np.all(prob.ineq(z + alpha * dz) >= (1.0 - tau) * c):
            break
        alpha *= 0.5
    return alpha


def _dual_update(lam: np.ndarray, sysm: NewtonSystem, dz: np.ndarray, c: np.ndarray,
                 c_new: np.ndarray, mu: float, icols: np.ndarray, tau: float) -> np.ndarray:
    """Primal-dual multipliers after a step: dlam = mu / c - lam - (lam / c) dc, the
    fraction-to-the-boundary rule on lam > 0, then lam kept within [1e-10, 1e10] mu / c_new
    (IPOPT's safeguard)."""
    dc = np.einsum("ib,ib->i", sysm.G, dz[icols])
    dlam = mu / c - lam - sysm.sigma * dc
    neg = dlam < 0.0
    a = min(1.0, float(np.min(-tau * lam[neg] / dlam[neg]))) if np.any(neg) else 1.0
    return np.clip(lam + a * dlam, 1e-10 * mu / c_new, 1e10 * mu / c_new)


def newton_subproblem(prob: SparseBarrierProblem, z: np.ndarray, mu: float, kind: str,
                      opt: BarrierOptions, tol: float | None = None,
                      warm: dict | None = None) -> tuple[np.ndarray, int, bool, str]:
    """Equality-constrained SQP with the exact Hessian of cost + barrier (our engine).

    Each iteration solves the sparse KKT system

        [ H   A^T ] [ dz ]     [ grad f_mu ]
        [ A    0  ] [ lam] = - [    h      ]

    (H = Hessian of F + mu sum phi(c), :func:`_newton_system`; A = dh/dz, exact; the
    curvature of h, which only the mass coupling u/m and |u| give, is left out) by a
    banded LU in the problem's ``kkt_order`` (SuperLU without one; _KKTAssembler.solve),
    then backtracks on the l1 merit
    f_mu + rho |h|_1 (rho >= 1.1 max |lam|) after a fraction-to-boundary rule
    (c >= 0.005 c_now) under the log barrier. With ``opt.primal_dual`` the log barrier's
    curvature uses multipliers of the inequalities (kept in ``warm["lam"]`` from one
    subproblem to the next) instead of mu / c^2: the primal-dual step of interior-point
    methods, same merit and same stopping rule. Stops when the Newton decrement
    dz^T H dz <= tol and max |h| <= eq_tol / 10. Returns (z, nit, ok, msg).
    """
    tol = opt.sub_tol if tol is None else tol
    barrier = kind != "none"
    phi = _phi_fn(kind, mu) if barrier else None
    kkt = _assembler(prob)
    icols = np.asarray(prob.ineq_cols)
    n, h_tol, tau, rho = prob.n, 0.1 * opt.eq_tol, 0.995, 0.0

    def evaluate(x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """f_mu, c, h and A's values at x (one propagation with sensitivities)."""
        jv = prob.eq_jac_values(x)
        c = prob.ineq(x)
        fb = prob.cost(x)[0] + (mu * float(np.sum(phi(c)[0])) if barrier else 0.0)
        return fb, c, prob.eq(x), jv

    f_mu, c, h, jvals = evaluate(z)
    lam = None
    if kind == "log" and opt.primal_dual:
        lam0 = None if warm is None else warm.get("lam")
        lam = (np.array(lam0) if lam0 is not None and len(lam0) == len(c)
               else mu / c)  # the last subproblem's multipliers, else the primal mu / c
        lam = np.clip(lam, 1e-10 * mu / c, 1e10 * mu / c)
    nit = 0
    for nit in range(1, opt.sub_maxiter + 1):
        sysm = _newton_system(prob, z, c, mu, phi, lam)
        try:
            sol = kkt.factor(sysm.hd, sysm.hb, jvals)(-np.concatenate([sysm.g, h]))
        except (RuntimeError, np.linalg.LinAlgError) as exc:  # singular KKT matrix
            return z, nit, False, f"KKT factorisation failed: {exc}"
        dz, y = sol[:n], sol[n:]
        dec = _decrement(prob, sysm, dz)
        rho = max(rho, 1.1 * float(np.max(np.abs(y), initial=0.0)))
        alpha = _fraction_to_boundary(prob, z, dz, c, tau) if kind == "log" else 1.0
        h1 = float(np.sum(np.abs(h)))
        merit0 = f_mu + rho * h1
        slope = min(float(sysm.g @ dz) - rho * h1, 0.0)
        for _ in range(40):
            zt = z + alpha * dz
            ft, ct, ht, jt = evaluate(zt)
            mt = ft + rho * float(np.sum(np.abs(ht)))
            if np.isfinite(mt) and mt <= merit0 + 1e-4 * alpha * slope:
                break
            alpha *= 0.5
        else:
            hmax = float(np.max(np.abs(h), initial=0.0))
            return z, nit, dec <= 1e3 * tol and hmax <= h_tol, (
                f"line search stalled (decrement {dec:.2e}, max |h| {hmax:.2e})")
        if lam is not None:
            lam = _dual_update(lam, sysm, alpha * dz, c, ct, mu, icols, tau)
            if warm is not None:
                warm["lam"] = lam
        z, f_mu, c, h, jvals = zt, ft, ct, ht, jt
        if dec <= tol and float(np.max(np.abs(h), initial=0.0)) <= h_tol:
            return z, nit, True, f"converged: decrement {dec:.2e} in {nit} Newton steps"
    return z, nit, False, "Newton iteration limit"


@dataclass
class PCStep:
    """One predictor-corrector direction: dz, the multipliers y of h, the inequalities'
    change dc (linearised) and dlam, and the barrier weight mu_t it aims at."""

    dz: np.ndarray
    y: np.ndarray
    dc: np.ndarray
    dlam: np.ndarray
    mu_t: float
    corrected: bool


def _max_step(v: np.ndarray, dv: np.ndarray, tau: float = 1.0) -> float:
    """Largest alpha in (0, 1] with v + alpha dv >= (1 - tau) v (v > 0)."""
    neg = dv < 0.0
    return min(1.0, float(np.min(-tau * v[neg] / dv[neg]))) if np.any(neg) else 1.0


def _predictor_corrector(kkt: _KKTAssembler, sysm: NewtonSystem, c: np.ndarray,
                         h: np.ndarray, lam: np.ndarray, jvals: np.ndarray,
                         mu_floor: float, corrector: bool = True) -> PCStep:
    """Mehrotra's predictor-corrector direction of the primal-dual log barrier.

    One factorisation of the KKT matrix (curvature lam / c) serves two solves: the affine
    (predictor) step aims at c lam = 0; the largest steps keeping c, lam >= 0 along it give
    the complementarity mu_aff it would reach, and the weight of the corrector is
    mu_t = (mu_aff / mu)^3 mu (mu = c.lam / m, Mehrotra's centering rule), at least
    ``mu_floor``; the corrector aims at c lam = mu_t - dc_aff dlam_aff (the second-order
    term of the complementarity). ``sysm.g`` must be the cost gradient alone (mu = 0).
    """
    n, icols = len(sysm.g), kkt.icols
    solve = kkt.factor(sysm.hd, sysm.hb, jvals)
    dz = solve(-np.concatenate([sysm.g, h]))[:n]
    dc_a = np.einsum("ib,ib->i", sysm.G, dz[icols])
    dlam_a = -lam - sysm.sigma * dc_a
    mu = float(c @ lam) / len(c)
    a_p, a_d = _max_step(c, dc_a), _max_step(lam, dlam_a)
    mu_aff = float((c + a_p * dc_a) @ (lam + a_d * dlam_a)) / len(c)
    mu_t = max(mu_floor, min(mu, (mu_aff / mu) ** 3 * mu))
    target = mu_t - dc_a * dlam_a if corrector else np.full(len(c), mu_t)
    g = _scatter_add(kkt, sysm.g.copy(), -(target / c)[:, None] * sysm.G)
    sol = solve(-np.concatenate([g, h]))
    dz = sol[:n]
    dc = np.einsum("ib,ib->i", sysm.G, dz[icols])
    return PCStep(dz, sol[n:], dc, target / c - lam - sysm.sigma * dc, mu_t, corrector)


def _merit_search(prob: SparseBarrierProblem, z: np.ndarray, dz: np.ndarray, c: np.ndarray,
                  h: np.ndarray, mu: float, rho: float, slope: float, tau: float
                  ) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Fraction-to-boundary, then Armijo backtracking on F + mu sum(-ln c) + rho |h|_1
    along dz; returns (alpha, z, c, h, A's values) at the accepted point, None if none."""
    phi = _phi_fn("log", mu)

    def merit(x: np.ndarray, cx: np.ndarray, hx: np.ndarray) -> float:
        return (prob.cost(x)[0] + mu * float(np.sum(phi(cx)[0]))
                + rho * float(np.sum(np.abs(hx))))

    m0 = merit(z, c, h)
    alpha = _boundary_step(prob, z, dz, c, tau)
    for _ in range(40):
        zt = z + alpha * dz
        jt = prob.eq_jac_values(zt)  # one propagation with sensitivities
        ct, ht = prob.ineq(zt), prob.eq(zt)
        mt = merit(zt, ct, ht)
        if np.all(ct > 0.0) and np.isfinite(mt) and mt <= m0 + 1e-4 * alpha * slope:
            return alpha, zt, ct, ht, jt
        alpha *= 0.5
    return None


def adaptive_path(prob: SparseBarrierProblem, z: np.ndarray, mu0: float, opt: BarrierOptions,
                  max_steps: int = 60) -> tuple[np.ndarray, np.ndarray, int, bool, str]:
    """Primal-dual log-barrier steps with the weight chosen at every step (Mehrotra's
    predictor-corrector, :func:`_predictor_corrector`; ours) from a point with c > 0, down
    to mu_final; returns (z, lam, steps, ok, msg) after the first step that aims at
    mu_final (the caller then solves that subproblem to its tolerance).

    Multipliers start at lam = mu0 / c. Each step: the corrector direction, shortened by
    the fraction-to-boundary rule (c >= 0.005 c_now, lam >= 0.005 lam_now), then
    backtracking on the l1 merit F + mu_t sum(-ln c) + rho |h|_1 of its own weight (the
    pure Newton direction of that weight, without the corrector, when the corrector is not
    a descent direction). Equalities need not hold at the start (Newton steps reach them).
    """
    kkt = _assembler(prob)
    tau, rho, mu_final = 0.995, 0.0, opt.mu_final
    c, h, jvals = prob.ineq(z), prob.eq(z), prob.eq_jac_values(z)
    lam = mu0 / c
    for it in range(1, max_steps + 1):
        sysm = _newton_system(prob, z, c, 0.0, _phi_fn("log", 1.0), lam)
        try:
            st = _predictor_corrector(kkt, sysm, c, h, lam, jvals, mu_final)
        except (RuntimeError, np.linalg.LinAlgError) as exc:
            return z, lam, it, False, f"KKT factorisation failed: {exc}"
        gphi = _scatter_add(kkt, sysm.g.copy(), -(st.mu_t / c)[:, None] * sysm.G)
        rho = max(rho, 1.1 * float(np.max(np.abs(st.y), initial=0.0)))
        h1 = float(np.sum(np.abs(h)))
        slope = float(gphi @ st.dz) - rho * h1
        if slope >= 0.0:  # corrector not a descent direction: the weight's Newton step
            st = _predictor_corrector(kkt, sysm, c, h, lam, jvals, st.mu_t, corrector=False)
            slope = min(float(gphi @ st.dz) - rho * h1, 0.0)
        trial = _merit_search(prob, z, st.dz, c, h, st.mu_t, rho, slope, tau)
        if trial is None:
            return z, lam, it, False, "line search stalled in the adaptive phase"
        alpha, z, ct, h, jvals = trial
        a_d = min(alpha, _max_step(lam, st.dlam, tau))
        lam = np.clip(lam + a_d * st.dlam, 1e-10 * st.mu_t / ct, 1e10 * st.mu_t / ct)
        c = ct
        mu_now = float(c @ lam) / len(c)
        if st.mu_t <= mu_final and mu_now <= 10.0 * mu_final:
            return z, lam, it, True, f"adaptive weights down to mu_final in {it} steps"
        if mu_now > 10.0 * mu0 or alpha < 1e-3:  # the multipliers grow: no interior optimum?
            return z, lam, it, False, (f"adaptive phase gave up after {it} steps (step "
                                       f"{alpha:.1e}, complementarity {mu_now:.1e})")
    return z, lam, max_steps, False, "adaptive phase: step limit"


def next_mu(mu: float, opt: BarrierOptions) -> float:
    """The next barrier weight: b mu (eq. 33) or min(b mu, mu^mu_power) (superlinear; also
    the fallback of "adaptive" when its predictor-corrector phase gives up)."""
    if opt.mu_update in ("superlinear", "adaptive"):
        return min(opt.b * mu, mu**opt.mu_power)
    return opt.b * mu


def _extrapolate(prob: BarrierProblem, z: np.ndarray, mu: float,
                 prev: tuple[float, np.ndarray], mu_now: float | None) -> np.ndarray:
    """Start of the next log subproblem by linear extrapolation along the barrier path.

    z(mu) is smooth in mu (the central path); from the solutions z_k at mu_k and z_{k-1}
    at mu_{k-1}, z(mu) ~ z_k + (mu - mu_k) / (mu_k - mu_{k-1}) (z_k - z_{k-1}) (for
    mu = b mu_k the factor is b). The step is halved until the start is strictly feasible
    (c > 0); if it never is, z_k itself is used. Our addition to the paper's scheme: it
    saves Newton steps where constraints are active (c ~ mu / lambda falls with mu).
    """
    mu_prev, z_prev = prev
    if mu_now is None or mu_now == mu_prev:
        return z
    step = (mu - mu_now) / (mu_now - mu_prev) * (z - z_prev)
    for _ in range(8):
        zt = z + step
        if np.all(prob.ineq(zt) > 0.0):
            return zt
        step = 0.5 * step
    return z


def _restore(prob: BarrierProblem, z: np.ndarray, mu: float, opt: BarrierOptions,
             cost_scale: float) -> tuple[np.ndarray, int, list[dict[str, float]], bool]:
    """Feasibility restoration: exterior penalty with weights mu, 10 mu, ... restore_mu_max.

    Returns (z, SQP iterations, history rows, found): found when z is strictly feasible
    with the equalities satisfied to ``log_switch_tol``.
    """
    rows: list[dict[str, float]] = []
    n_it = 0
    ok = False
    while mu <= opt.restore_mu_max:
        z, nit, success, _ = solve_subproblem(prob, z, mu, "restore", opt,
                                              max(opt.sub_tol, opt.sub_tol_mu))
        n_it += nit
        c = prob.ineq(z)
        viol = float(np.max(np.maximum(-c, 0.0))) if c.size else 0.0
        defect = float(np.max(np.abs(prob.eq(z))))
        ok = bool(np.all(c > 0.0)) and defect <= opt.log_switch_tol
        rows.append({"mu": mu, "cost": prob.cost(z)[0] * cost_scale, "max_defect": defect,
                     "max_violation": viol, "sqp_iterations": float(nit), "log_barrier": 0.0,
                     "sub_success": float(success)})
        if ok:
            break
        mu *= 10.0
    return z, n_it, rows, ok


def _history_row(prob: BarrierProblem, z: np.ndarray, mu: float, nit: int, log: bool,
                 success: bool, cost_scale: float) -> dict[str, float]:
    """One row of BarrierResult.history at the end of an outer iteration."""
    c = prob.ineq(z)
    return {"mu": mu, "cost": prob.cost(z)[0] * cost_scale,
            "max_defect": float(np.max(np.abs(prob.eq(z)))),
            "max_violation": float(np.max(np.maximum(-c, 0.0))) if c.size else 0.0,
            "sqp_iterations": float(nit), "log_barrier": float(log),
            "sub_success": float(success)}


def _adaptive_phase(prob: SparseBarrierProblem, z: np.ndarray, mu: float, opt: BarrierOptions,
                    cost_scale: float) -> tuple[np.ndarray, float, dict, bool, dict]:
    """:func:`adaptive_path` from z as one outer iteration: (z, mu, warm multipliers,
    reached, history row). Reached: z is near the mu_final subproblem's solution; if not,
    the weight rule falls back to superlinear from the same z (no state kept)."""
    za, lam, nit, ok, _ = adaptive_path(prob, z, mu, opt)
    row = _history_row(prob, za, opt.mu_final if ok else mu, nit, True, ok, cost_scale)
    return (za, opt.mu_final, {"lam": lam}, True, row) if ok else (z, mu, {}, False, row)


def barrier_solve(prob: BarrierProblem, z0: np.ndarray, opt: BarrierOptions,
                  cost_scale: float = 1.0) -> BarrierResult:
    """Run the barrier method from z0 (feasible or not). ``cost_scale`` converts F to J."""
    t_start = time.perf_counter()
    z = np.array(z0, dtype=float)
    mu = opt.mu0
    hist: list[dict[str, float]] = []
    n_inner, best_viol, best_z, at_cap = 0, math.inf, z, 0
    restored = restore_ran = False
    status: Literal["ok", "not_converged", "infeasible"] = "not_converged"
    message = f"barrier method stopped after {opt.max_outer} outer iterations"
    warm: dict = {}  # primal-dual multipliers carried between log subproblems
    prev: tuple[float, np.ndarray] | None = None  # (mu, z) of the log subproblem before
    mu_now: float | None = None  # mu of the last solved log subproblem (z is its solution)
    adapted = False  # the adaptive phase reached mu_final (log barrier from then on)
    adapt = opt.mu_update == "adaptive" and opt.engine == "newton" and opt.primal_dual
    for k in range(opt.max_outer):
        c = prob.ineq(z)
        if adapt and c.size and np.all(c > 0.0):  # once: weights step by step to mu_final
            adapt = False
            z, mu, warm, adapted, row = _adaptive_phase(prob, z, mu, opt, cost_scale)
            n_inner += int(row["sqp_iterations"])
            hist.append(row)
            continue
        inside = np.all(c > 0.0) and (
            adapted or np.max(np.abs(prob.eq(z))) <= opt.log_switch_tol)
        kind = "log" if inside else "modified"
        z_solved = z
        if kind == "log" and opt.extrapolate and prev is not None and mu < prev[0]:
            z = _extrapolate(prob, z, mu, prev, mu_now)
        last = mu <= opt.mu_final * (1 + 1e-12)
        tol = opt.sub_tol if last else max(opt.sub_tol, opt.sub_tol_mu * mu)
        z, nit, success, sub_msg = solve_subproblem(prob, z, mu, kind, opt, tol, warm)
        n_inner += nit
        prev = (mu_now, z_solved) if kind == "log" and mu_now is not None else None
        mu_now = mu if kind == "log" else None
        hist.append(_history_row(prob, z, mu, nit, kind == "log", success, cost_scale))
        c = prob.ineq(z)
        viol, defect = hist[-1]["max_violation"], hist[-1]["max_defect"]
        feasible = bool(np.all(c > 0.0))
        if defect <= 1e3 * opt.eq_tol and viol < best_viol:
            best_viol, best_z = viol, z
        if kind == "log" and feasible and mu <= opt.mu_final * (1 + 1e-12):
            if defect <= opt.eq_tol:
                status, message = "ok", (f"converged: mu={mu:.3g}, max defect {defect:.2e}, "
                                         f"{len(hist)} outer / {n_inner} SQP iterations"
                                         + (" (after feasibility restoration)" if restored
                                            else ""))
            else:
                message = (f"barrier path done but defect {defect:.2e} > {opt.eq_tol:.1e} "
                           f"(last SQP: {sub_msg})")
            break
        if kind == "modified" and not feasible:
            if mu >= opt.mu_max:
                at_cap += 1
                if at_cap >= 2:
                    restore_ran = restore_ran or opt.restore
                    z_r, n_r, rec, found = (_restore(prob, best_z, mu, opt, cost_scale)
                                            if opt.restore else (best_z, 0, [], False))
                    n_inner += n_r
                    hist += rec
                    if found:
                        z, mu, restored = z_r, opt.mu0, True
                        continue
                    status = "infeasible"
                    message = (f"no feasible point: best max violation {best_viol:.3e} "
                               f"(in units of the scaled constraint c) at mu={mu:.3g}"
                               + (", restoration phase included" if opt.restore else ""))
                    z = best_z
                    break
            mu = min(mu / opt.b, opt.mu_max)
        else:
            mu = max(next_mu(mu, opt), opt.mu_final)
        if time.perf_counter() - t_start > opt.time_limit:
            message = f"time limit {opt.time_limit:.0f} s reached after {k + 1} outer iterations"
            break
    return BarrierResult(z=z, status=status, message=message, history=hist,
                         n_outer=len(hist), n_inner=n_inner, best_violation=best_viol,
                         restoration_used=restore_ran)
