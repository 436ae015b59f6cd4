"""The paper's explicit pseudo-dynamic method (seed paper section 3, eqs. 1-3, 1bis/2bis).

A stationary system f_i(x) = 0 (eq. 1) is replaced by c_i dx_i/dt = f_i(x) (eq. 2); the
derivatives dx_i/dt = f_i(x)/c_i (eq. 3) are integrated with explicit Euler steps of length
dt until every |f_i| is below its tolerance. Variables that the equations give in closed form
(eq. 1bis) are not integrated: the model evaluates them from the integrated ones at every step
(eq. 2bis) and returns them as ``y``.

The solver works on a *batch* of m independent cases at once (shape (m, n)); each case has its
own convergence mask and stops being updated (and evaluated) once converged, so a batch gives
the same numbers as m separate one-case calls.

Stability: for a scalar equation with |df/dx| <= L the explicit update
x <- x + dt/c f(x) is a contraction iff dt L / c < 2, and monotone (no overshoot) iff
dt L / c <= 1. Above 2 the iteration oscillates with growing or locked amplitude; the solver
then reports non-convergence (never an answer).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tasks.hydraulics.batch import (
    HIST_POINTS_PER_OCTAVE,
    BatchHistory,
    StationaryProblem,
    classify,
    evaluate,
    projected,
    record_mask,
    scaled_norm,
)


@dataclass
class PseudoDynamicResult:
    """Outcome of a batch solve. Arrays have one row per case.

    ``history`` keeps every step of short runs and about HIST_POINTS_PER_OCTAVE points per
    doubling of the step count of long ones (always the first and last evaluation).
    ``status`` per case: "converged", "max_steps" (not converged in the step budget) or
    "diverged" (non-finite value or left the admissible box ``x_limit``). ``residual`` is the
    largest |f_i| / ftol_i at the last evaluation (projected on the bounds), so <= 1 when
    converged. ``steps`` counts Euler updates, ``nfev`` model evaluations per case.
    """

    x: np.ndarray
    y: np.ndarray
    f: np.ndarray
    status: np.ndarray
    steps: np.ndarray
    nfev: np.ndarray
    residual: np.ndarray
    history: BatchHistory | None


def solve_pseudo_dynamic(problem: StationaryProblem) -> PseudoDynamicResult:
    """Integrate c_i dx_i/dt = f_i(x) (eq. 2) by explicit Euler (eq. 3) for a batch of cases.

    Every step: the model gives the net flows f (eq. 1) and the explicit flows y (eq. 2bis)
    at the current pressures; cases whose flows balance stop; the others take the step
    x <- x + dt/c f(x) of eq. 3 and are clipped to the hard bounds ``lower``/``upper`` (a
    component resting on a bound with f pushing outwards counts as balanced).
    """
    b = problem.arrays()
    x = b.x
    m, n = b.shape
    steps = np.zeros(m, dtype=np.int64)
    nfev = np.zeros(m, dtype=np.int64)
    status = np.full(m, "running", dtype=object)
    residual = np.full(m, np.inf)
    f_last = np.full((m, n), np.nan)
    y_last: np.ndarray | None = None
    history = BatchHistory() if problem.record else None
    active = np.arange(m)

    while active.size:
        # eq. 1 / 2bis at the current pressures of the running cases
        xa = x[active]
        fa, ya = evaluate(problem.model, xa, active)
        if y_last is None:
            y_last = np.full((m, ya.shape[1]), np.nan)
        nfev[active] += 1
        fp = projected(fa, xa, b.lower[active], b.upper[active])
        f_last[active] = fa
        y_last[active] = ya
        res = scaled_norm(fp, b.ftol[active])
        residual[active] = res
        bad = ~np.isfinite(res) | np.any(np.abs(xa) > b.x_limit[active], axis=1)
        keep = classify(status, active, res, bad, steps[active] >= b.max_steps[active])
        if history is not None:
            rec = ~keep | record_mask(steps[active], HIST_POINTS_PER_OCTAVE)
            history.append(active[rec], steps[active[rec]] * b.dt[active[rec]], xa[rec],
                           ya[rec])
        if not keep.all():  # same array object while the active set is unchanged
            active, xa, fp = active[keep], xa[keep], fp[keep]
        if not active.size:
            break
        # eq. 3 integrated by one explicit Euler step, then clipped to the hard bounds
        xa = xa + (b.dt[active, None] / b.c[active]) * fp
        x[active] = np.clip(xa, b.lower[active], b.upper[active])
        steps[active] += 1

    assert y_last is not None
    return PseudoDynamicResult(x=x, y=y_last, f=f_last, status=status, steps=steps, nfev=nfev,
                               residual=residual, history=history)
