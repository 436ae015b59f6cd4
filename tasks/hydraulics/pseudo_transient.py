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
:func:`tasks.hydraulics.pseudo_dynamic.solve_pseudo_dynamic`, on the same
:class:`tasks.hydraulics.batch.StationaryProblem`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tasks.hydraulics.batch import (
    BatchArrays,
    BatchHistory,
    StationaryProblem,
    classify,
    evaluate,
    projected,
    scaled_norm,
)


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


def solve_pseudo_transient(problem: StationaryProblem) -> PseudoTransientResult:
    """Solve f(x) = 0 for a batch by SER pseudo-transient continuation (see module doc).

    Needs ``problem.jacobian``; the first step is ``dt0_ser`` (s), grown up to ``dt_max``.
    """
    if problem.jacobian is None:
        raise ValueError("pseudo_transient needs the problem's jacobian")
    b = problem.arrays()
    m, _ = b.shape
    r = PseudoTransientResult(x=b.x, y=np.zeros((m, 0)), f=np.zeros((m, 0)),
                              status=np.full(m, "running", dtype=object),
                              steps=np.zeros(m, dtype=np.int64),
                              nfev=np.ones(m, dtype=np.int64), njev=np.zeros(m, dtype=np.int64),
                              residual=np.zeros(m), t=np.zeros(m),
                              history=BatchHistory() if problem.record else None)
    r.f, r.y = evaluate(problem.model, r.x, np.arange(m))
    r.residual = scaled_norm(projected(r.f, r.x, b.lower, b.upper), b.ftol)
    if r.history is not None:
        r.history.append(np.arange(m), r.t, r.x, r.y)
    dt = np.array(b.dt0_ser)

    active = np.arange(m)
    while True:
        res_a = r.residual[active]
        keep = classify(r.status, active, res_a, ~np.isfinite(res_a),
                        r.steps[active] >= b.max_steps[active])
        if not keep.all():  # same array object while the active set is unchanged
            active = active[keep]
        if not active.size:
            break
        _ser_step(problem, b, r, dt, active)
    return r


def _ser_step(problem: StationaryProblem, b: BatchArrays, r: PseudoTransientResult,
              dt: np.ndarray, active: np.ndarray) -> None:
    """One linearly implicit step (diag(c)/dt - J) dx = f of the active cases, in place.

    A trial whose residual is not finite or that leaves the box is rejected (dt / 4); an
    accepted one advances x and the pseudo time and grows dt by SER.
    """
    n = b.shape[1]
    xa = r.x[active]
    fa = projected(r.f[active], xa, b.lower[active], b.upper[active])
    J = np.asarray(problem.jacobian(xa, active), dtype=float).reshape(  # type: ignore[misc]
        active.size, n, n)
    r.njev[active] += 1
    A = np.eye(n)[None] * (b.c[active] / dt[active, None])[:, :, None] - J
    # a variable held on a bound stays there: its row becomes dx_i = 0
    held = (fa == 0) & ((xa <= b.lower[active]) | (xa >= b.upper[active]))
    A = np.where(held[:, :, None], np.eye(n)[None], A)
    rhs = np.where(held, 0.0, fa)
    try:
        dx = np.linalg.solve(A, rhs[:, :, None])[:, :, 0]
    except np.linalg.LinAlgError:  # a singular step matrix: least squares, case by case
        dx = np.stack([np.linalg.lstsq(a, v, rcond=None)[0] for a, v in zip(A, rhs,
                                                                          strict=True)])
    xn = np.clip(xa + dx, b.lower[active], b.upper[active])
    fn, yn = evaluate(problem.model, xn, active)
    r.nfev[active] += 1
    rn = scaled_norm(projected(fn, xn, b.lower[active], b.upper[active]), b.ftol[active])
    reject = ~np.isfinite(rn) | np.any(np.abs(xn) > b.x_limit[active], axis=1)
    acc = active[~reject]
    r.steps[active] += 1
    dt[active[reject]] *= 0.25
    if acc.size:
        ok = ~reject
        r.t[acc] += dt[acc]
        # SER: dt_{k+1} = dt_k ||f_k|| / ||f_{k+1}||, capped at dt_max
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            grown = dt[acc] * (r.residual[acc] / rn[ok])
        dt[acc] = np.where(np.isnan(grown), b.dt_max[acc], np.minimum(grown, b.dt_max[acc]))
        r.x[acc], r.f[acc], r.y[acc], r.residual[acc] = xn[ok], fn[ok], yn[ok], rn[ok]
        if r.history is not None:
            r.history.append(acc, r.t[acc], xn[ok], yn[ok])

