"""Pseudo-transient continuation with switched evolution relaxation (SER) time steps.

The modern, linearly implicit form of the paper's pseudo-dynamic method (Kelley & Keyes 1998;
PETSc TSPSEUDO): with the same fictitious capacities c_i as the explicit method, each step
solves

    (diag(c) / dt_k - J(x_k)) dx = f(x_k),       x_{k+1} = x_k + dx,

and grows the pseudo time step by SER, dt_{k+1} = dt_k ||f(x_k)|| / ||f(x_{k+1})||, capped at
``dt_max``. As dt grows the step tends to Newton's; with small dt it follows the stable
pseudo-dynamics, so it converges where Newton from a poor guess may not. A step whose residual
is not finite, or that leaves the admissible box, is rejected and retried with dt / 4.

Works on a batch of m cases (shape (m, n)) with per-case masks, like
:func:`tasks.hydraulics.pseudo_dynamic.solve_pseudo_dynamic`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tasks.hydraulics.pseudo_dynamic import BatchHistory, Model, projected

# jac(x_active, idx) -> (m_a, n, n) Jacobian df/dx of the model's residuals.
Jacobian = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass
class PseudoTransientResult:
    """Outcome of a batch solve (one row per case); fields as in PseudoDynamicResult.

    ``nfev`` counts residual evaluations (including rejected trial steps), ``njev``
    Jacobian evaluations; ``t`` is the accumulated pseudo time (s).
    """

    x: np.ndarray
    y: np.ndarray
    f: np.ndarray
    status: np.ndarray
    steps: np.ndarray
    nfev: np.ndarray
    njev: np.ndarray
    residual: np.ndarray
    t: np.ndarray
    history: BatchHistory | None


def _norm(f: np.ndarray, ftol: np.ndarray) -> np.ndarray:
    return np.max(np.abs(f) / ftol, axis=1)


def solve_pseudo_transient(
    model: Model,
    jac: Jacobian,
    x0: np.ndarray,
    c: np.ndarray,
    dt0: np.ndarray | float,
    ftol: np.ndarray,
    max_steps: np.ndarray | int,
    *,
    dt_max: np.ndarray | float = 1e6,
    lower: np.ndarray | float = -np.inf,
    upper: np.ndarray | float = np.inf,
    x_limit: np.ndarray | float = np.inf,
    record: bool = True,
) -> PseudoTransientResult:
    """Solve f(x) = 0 for a batch by SER pseudo-transient continuation (see module doc).

    Shapes as in solve_pseudo_dynamic; dt0, dt_max in s (per case or scalar).
    """
    x = np.array(x0, dtype=float, ndmin=2)
    m, n = x.shape
    c = np.broadcast_to(np.asarray(c, dtype=float), (m, n))
    ftol = np.broadcast_to(np.asarray(ftol, dtype=float), (m, n))
    dt = np.array(np.broadcast_to(np.asarray(dt0, dtype=float), (m,)))
    dt_max = np.broadcast_to(np.asarray(dt_max, dtype=float), (m,))
    max_steps = np.broadcast_to(np.asarray(max_steps, dtype=np.int64), (m,))
    lower = np.broadcast_to(np.asarray(lower, dtype=float), (m, n))
    upper = np.broadcast_to(np.asarray(upper, dtype=float), (m, n))
    x_limit = np.broadcast_to(np.asarray(x_limit, dtype=float), (m, n))
    x = np.clip(x, lower, upper)

    f, y = model(x, np.arange(m))
    f = np.asarray(f, dtype=float).reshape(m, n)
    y = np.asarray(y, dtype=float).reshape(m, -1)
    nfev = np.ones(m, dtype=np.int64)
    njev = np.zeros(m, dtype=np.int64)
    steps = np.zeros(m, dtype=np.int64)
    t = np.zeros(m)
    status = np.full(m, "running", dtype=object)
    fp = projected(f, x, lower, upper)
    residual = _norm(fp, ftol)
    history = BatchHistory() if record else None
    if history is not None:
        history.append(np.arange(m), t, x, y)
    eye = np.eye(n)

    active = np.arange(m)
    while True:
        res_a = residual[active]
        done = res_a <= 1.0
        bad = ~np.isfinite(res_a)
        out = steps[active] >= max_steps[active]
        status[active[done]] = "converged"
        status[active[bad & ~done]] = "diverged"
        status[active[out & ~done & ~bad]] = "max_steps"
        stop = done | bad | out
        if stop.any():  # same array object while the active set is unchanged
            active = active[~stop]
        if not active.size:
            break
        xa = x[active]
        fa = projected(f[active], xa, lower[active], upper[active])
        J = np.asarray(jac(xa, active), dtype=float).reshape(active.size, n, n)
        njev[active] += 1
        A = np.eye(n)[None] * (c[active] / dt[active, None])[:, :, None] - J
        # a variable held on a bound stays there: its row becomes dx_i = 0
        held = (fa == 0) & ((xa <= lower[active]) | (xa >= upper[active]))
        A = np.where(held[:, :, None], eye[None], A)
        rhs = np.where(held, 0.0, fa)
        try:
            dx = np.linalg.solve(A, rhs[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            dx = np.stack([np.linalg.lstsq(a, r, rcond=None)[0] for a, r in zip(A, rhs,
                                                                              strict=True)])
        xn = np.clip(xa + dx, lower[active], upper[active])
        fn, yn = model(xn, active)
        fn = np.asarray(fn, dtype=float).reshape(active.size, n)
        yn = np.asarray(yn, dtype=float).reshape(active.size, -1)
        nfev[active] += 1
        rn = _norm(projected(fn, xn, lower[active], upper[active]), ftol[active])
        reject = ~np.isfinite(rn) | np.any(np.abs(xn) > x_limit[active], axis=1)
        acc = active[~reject]
        steps[active] += 1
        dt[active[reject]] *= 0.25
        if acc.size:
            ok = ~reject
            t[acc] += dt[acc]
            # SER: dt_{k+1} = dt_k ||f_k|| / ||f_{k+1}||, capped at dt_max
            with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
                grown = dt[acc] * (residual[acc] / rn[ok])
            dt[acc] = np.where(np.isnan(grown), dt_max[acc], np.minimum(grown, dt_max[acc]))
            x[acc], f[acc], y[acc], residual[acc] = xn[ok], fn[ok], yn[ok], rn[ok]
            if history is not None:
                history.append(acc, t[acc], xn[ok], yn[ok])

    return PseudoTransientResult(x=x, y=y, f=f, status=status, steps=steps, nfev=nfev,
                                 njev=njev, residual=residual, t=t, history=history)


def fd_jacobian(model: Model, x: np.ndarray, idx: np.ndarray, f0: np.ndarray,
                scale: np.ndarray) -> np.ndarray:
    """Forward-difference Jacobian (m_a, n, n) of the model's residuals (n extra evaluations)."""
    m_a, n = x.shape
    J = np.empty((m_a, n, n))
    for j in range(n):
        h = 1e-7 * np.maximum(np.abs(x[:, j]), scale[:, j])
        xj = x.copy()
        xj[:, j] += h
        fj, _ = model(xj, idx)
        J[:, :, j] = (np.asarray(fj).reshape(m_a, n) - f0) / h[:, None]
    return J
